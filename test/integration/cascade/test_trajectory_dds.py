"""Trajectory mode over DDS ([OptPZT]'s move): a quintic 0 → π/2 rad in 0.5 s sent on
trajectory_command is executed by velocity_controller (feed-forward + position correction)
on piezo_link in lockstep; the hub ends at π/2."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_nodes.models.registry import build_plant
from flexarm_studies.paper_runs import quintic

from .conftest import Extra, run_until, series

pytestmark = pytest.mark.ros


def accepted(probe) -> bool:
    return any(e.name == 'velocity_controller' and e.message.startswith('trajectory accepted')
               for s in probe.msgs['status'] for e in cv.read_status(s))


def test_quintic_trajectory_is_executed(procs, probe):
    """No race with DDS matching: the plant steps only when the probe, too, has answered each
    sample (its pzt_voltage), so the lockstep graph holds t_0 (the plant resends it) while the
    trajectory is (re)sent until the controller, which has heard joint_states(t_0), reports it
    accepted; the probe then hears every sample from t_0. (Before any joint state the
    controller rejects a trajectory: it does not know where the arm is.)"""
    extra = Extra(probe)
    traj = extra.publisher('trajectory_command')
    procs.start_node('vc', 'velocity_controller', params={
        'robot': 'piezo_link', 'bandwidth_hz': 10.0, 'lockstep': True,
        'status_period': 0.1})
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'piezo_link', 'clock_mode': 'lockstep', 'marker_rate': 0.0,
        'lockstep_inputs': ['motor_effort', 'pzt_voltage'], 'stop_after': 2.0})
    assert probe.spin_until(lambda: traj.get_subscription_count() > 0, 30)
    # stamped 1.0 s: it starts then (sim time); nothing moves before
    msg = cv.make_joint_trajectory(quintic('hub'), stamp_ns=1_000_000_000)
    for _ in range(60):
        traj.publish(msg)
        if probe.spin_until(lambda: accepted(probe), 1.0):
            break
    assert accepted(probe), 'velocity_controller never reported the trajectory accepted'
    pzt = build_plant('piezo_link').pzt_names
    probe.on('joint_states', lambda m: probe.pub['pzt_voltage'].publish(cv.make_joint_state(
        pzt, cv.stamp_to_ns(m.header.stamp), effort=np.zeros(len(pzt)))))
    run_until(probe, 2.0)
    t, q = series(probe.msgs['joint_states'], 'position', 0)
    assert t[0] == 0.0                                         # every sample from t_0
    assert np.all(np.abs(q[t < 0.99]) < 1e-6)                 # nothing before its start
    assert q[-1] == pytest.approx(np.pi / 2, abs=2e-3)
    mid = np.argmin(np.abs(t - 1.25))                          # half-way: s = 0.5
    assert q[mid] == pytest.approx(np.pi / 4, abs=0.05)
