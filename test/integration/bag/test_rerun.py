"""Re-run a node on recorded data: the planner is fed from a bag (with /clock) and its new
output is recorded beside the recorded one (remapped away)."""
from __future__ import annotations

import pytest

from flexarm_nodes.runtime.launcher import node_argv

pytestmark = pytest.mark.ros
RATE = 500
SECONDS = 3.0


def _recorded_run(path):
    """3 s of tudora3 joint_states + /clock + an old velocity_reference, a goal at the start
    (the planner commands nothing before its first goal)."""
    from rclpy.serialization import serialize_message

    from flexarm_msgs_py.convert import make_clock, make_joint_state
    from flexarm_nodes.bag.interfaces import QosProfile, TopicInfo
    from flexarm_nodes.bag.writer import BagWriter

    names = ('joint1', 'joint2', 'joint3')
    topics = {'/flexarm/joint_states': 'sensor_msgs/msg/JointState',
              '/flexarm/velocity_reference': 'sensor_msgs/msg/JointState',
              '/flexarm/goal': 'sensor_msgs/msg/JointState', '/clock': 'rosgraph_msgs/msg/Clock'}
    with BagWriter(path) as w:
        for name, type_name in topics.items():
            w.add_topic(TopicInfo(name, type_name, offered_qos=(QosProfile(),)))
        for k in range(int(SECONDS * RATE)):
            ns = k * 1_000_000_000 // RATE + 1_000_000_000
            w.write('/clock', serialize_message(make_clock(ns)), ns)
            w.write('/flexarm/joint_states', serialize_message(make_joint_state(
                names, ns, position=[0.0, -0.5, 0.0], velocity=[0.0] * 3,
                effort=[0.0] * 3)), ns)
            if k % (RATE // 20) == 0:
                w.write('/flexarm/velocity_reference', serialize_message(make_joint_state(
                    names, ns, velocity=[9.0, 9.0, 9.0])), ns)
            if k == 0:
                w.write('/flexarm/goal', serialize_message(make_joint_state(
                    names, ns, position=[0.4, -0.3, 0.2])), ns)
    return path


def test_planner_rerun_on_recorded_data_recorded_beside_the_old_output(tmp_path, procs,
                                                                       status_watch):
    from flexarm_nodes.cli.bag_series import load_run
    from flexarm_nodes.metrics.run_metrics import solve_time_stats

    src = _recorded_run(tmp_path / 'run')
    out = tmp_path / 'rerun'
    procs.start('mpc_planner', node_argv('mpc_planner', params={'use_sim_time': True}))
    procs.start('recorder', node_argv('recorder', params={
        'out': str(out), 'include_regex': 'velocity_reference|status', 'use_sim_time': True}))
    procs.start('player', node_argv('player', params={
        'bag': str(src), 'clock': True, 'wait_for_subscribers': 30.0,
        'remaps': 'velocity_reference:=velocity_reference_recorded'}))
    n_old = int(SECONDS * 20)
    status_watch(lambda v: int(v.get('/flexarm/velocity_reference_recorded.count', 0)) >= n_old
                 and int(v.get('/flexarm/velocity_reference.count', 0)) >= 20, timeout=90)
    procs.stop()
    run = load_run(out)
    new = run.velocity_reference
    assert new is not None and len(new) >= 20
    assert abs(new.values).max() < 1.0  # the planner's μ, not the recorded 9 rad/s
    assert (abs(new.values[-5:]) > 1e-3).any()  # it is moving toward the goal
    assert run.topics['/flexarm/velocity_reference_recorded'] >= n_old
    stats = solve_time_stats(run.status)
    assert stats and stats['n'] >= 10
    # log times are the recorded time line (sim time from the played /clock)
    assert 1.0 <= new.t[0] <= 1.0 + SECONDS
