"""/diagnostics over real DDS: plant_sim, velocity_controller and mpc_planner (realtime, each
its own process) each publish one DiagnosticStatus named '<fully qualified node name>:
health' with the robot as hardware_id, on the absolute topic with diagnostic_updater's QoS;
the level follows the node's health (OK running, WARN once the plant is gone)."""
from __future__ import annotations

import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level
from test.integration.conftest import spin_until

pytestmark = pytest.mark.ros
NODES = ('plant_sim', 'velocity_controller', 'mpc_planner')
NAMES = {f'/flexarm/{n}: health' for n in NODES}


@pytest.fixture
def diagnostics(ros_context):
    """A subscriber in another namespace (the topic is absolute) with the latest status per
    name."""
    import rclpy
    from rclpy.experimental import EventsExecutor

    node = rclpy.create_node('monitor', namespace='/elsewhere', context=ros_context)
    latest, arrays = {}, []
    spec = topic('diagnostics')

    def on_array(msg):
        arrays.append(msg)
        for e in cv.read_status(msg):
            latest[e.name] = e

    node.create_subscription(spec.msg_class(), spec.name, on_array, topic_qos('diagnostics'))
    executor = EventsExecutor(context=ros_context)
    executor.add_node(node)
    try:
        yield executor, latest, arrays
    finally:
        executor.shutdown()
        node.destroy_node()


def test_every_node_reports_its_health_on_diagnostics(procs, diagnostics):
    executor, latest, arrays = diagnostics
    procs.start_node('plant', 'plant_sim', params={'robot': 'tudora3', 'marker_rate': 0.0})
    procs.start_node('vc', 'velocity_controller', params={'robot': 'tudora3'})
    procs.start_node('mpc', 'mpc_planner')

    def all_ok():      # (before its first status a node says OK 'starting', no values)
        return NAMES <= set(latest) and all(latest[n].level == Level.OK and latest[n].values
                                            for n in NAMES)

    assert spin_until(executor, all_ok, 120), {n: (e.level, e.message)
                                               for n, e in latest.items()}
    assert all(len(a.status) == 1 for a in arrays)        # one DiagnosticStatus per node
    for name in NAMES:
        e = latest[name]
        assert e.hardware_id == 'tudora3' and e.message and e.values, e
    assert 'state' in latest['/flexarm/mpc_planner: health'].values     # key/values as today

    plant = next(c for c in procs.children if c.name == 'plant')
    plant.proc.terminate()
    plant.proc.wait(timeout=30)
    lost = {'/flexarm/velocity_controller: health', '/flexarm/mpc_planner: health'}
    assert spin_until(executor, lambda: all(latest[n].level == Level.WARN for n in lost), 60), \
        {n: (e.level, e.message) for n, e in latest.items()}
    assert 'joint_states' in latest['/flexarm/mpc_planner: health'].message
