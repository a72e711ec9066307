"""Trajectory mode over DDS (seed 000's move): a quintic 0 → π/2 rad in 0.5 s sent on
trajectory_command is executed by velocity_controller (feed-forward + position correction)
on piezo_link in lockstep; the hub ends at π/2."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_nodes.control.paper_runs import quintic

from .conftest import Extra, run_until, series, wait_for_plant

pytestmark = pytest.mark.ros


def test_quintic_trajectory_is_executed(procs, probe):
    extra = Extra(probe)
    traj = extra.publisher('trajectory_command')
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'piezo_link', 'clock_mode': 'lockstep', 'marker_rate': 0.0,
        'stop_after': 2.0})
    wait_for_plant(probe)
    procs.start_node('vc', 'velocity_controller', params={
        'robot': 'piezo_link', 'bandwidth_hz': 10.0, 'lockstep': True,
        'status_period': 0.1})
    assert probe.spin_until(lambda: traj.get_subscription_count() > 0, 30)
    # stamped 1.0 s: it starts then (sim time), whenever it arrives before
    traj.publish(cv.make_joint_trajectory(quintic('hub'), stamp_ns=1_000_000_000))
    run_until(probe, 2.0)
    t, q = series(probe.msgs['joint_states'], 'position', 0)
    assert np.all(np.abs(q[t < 0.99]) < 1e-6)                 # nothing before its start
    assert q[-1] == pytest.approx(np.pi / 2, abs=2e-3)
    mid = np.argmin(np.abs(t - 1.25))                          # half-way: s = 0.5
    assert q[mid] == pytest.approx(np.pi / 4, abs=0.05)
