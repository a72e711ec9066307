"""The lockstep tudora3 stack the planner's DDS tests drive: plant_sim, velocity_controller and
mpc_planner as processes, the probe listening to the planner's status."""
from __future__ import annotations

import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic

Q0 = [0.0, -0.3, 0.4]
NAMES = ('joint1', 'joint2', 'joint3')
START_S = 90.0          # wall seconds the stack may take to come up on a loaded host


def sim_time(probe) -> float:
    """Stamp of the probe's newest joint_states [s] (-1 before the first)."""
    js = probe.msgs['joint_states']
    return cv.stamp_to_ns(js[-1].header.stamp) / 1e9 if js else -1.0


def joints(probe):
    """(positions, velocities) of the probe's newest joint_states."""
    m = probe.msgs['joint_states'][-1]
    return (cv.read_joint_field(m, 'position', NAMES), cv.read_joint_field(m, 'velocity', NAMES))


@pytest.fixture
def stack(procs, probe):
    """(probe, goal publisher, planner status values, planner events) of a running stack."""
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'tudora3', 'clock_mode': 'lockstep', 'initial_q': Q0, 'marker_rate': 0.0,
        'lockstep_inputs': ['motor_effort']})
    procs.start_node('vc', 'velocity_controller', params={
        'robot': 'tudora3', 'lockstep': True, 'reference_period': 0.05})
    procs.start_node('mpc', 'mpc_planner', params={'lockstep': True})
    planner, events = [], []

    def on_status(msg):
        for e in cv.read_status(msg):
            if e.name == 'mpc_planner':
                (events if 'event' in e.values else planner).append(e.values)

    probe.on('status', on_status)
    goal_pub = probe.node.create_publisher(topic('goal').msg_class(), topic('goal').name,
                                           topic_qos('goal'))
    # the probe must hear the plant too: a lockstep run can finish a short move within the
    # few seconds a missed discovery announcement can delay that
    assert probe.spin_until(lambda: goal_pub.get_subscription_count() > 0 and
                            len(planner) > 5 and probe.msgs['joint_states'], START_S), \
        'stack did not start'
    return probe, goal_pub, planner, events
