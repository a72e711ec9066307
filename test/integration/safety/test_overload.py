"""Overload: CPU hogs during a move keep the arm within its limits (the realtime plant slows
its sim time instead of integrating stale commands); an overloaded graph at SCHED_FIFO still
stops within a couple of seconds on SIGINT/SIGTERM."""
import os
import signal
import subprocess
import sys

import pytest

from flexarm_msgs_py import convert as cv
from test.integration.safety.conftest import PLANNER_SPEED, SPEED_MARGIN

pytestmark = pytest.mark.ros

GOAL = [0.0, -0.7854, 1.5708]
HOG = 'while True: pass'
STOP_WITHIN_S = 5.0     # the stop guard's deadline (3 s) plus process teardown


def _hogs(n: int) -> list[subprocess.Popen]:
    return [subprocess.Popen([sys.executable, '-c', HOG]) for _ in range(n)]


def _end(hogs) -> None:
    for h in hogs:
        h.kill()
        h.wait()


def test_two_cpu_hogs_during_a_move_keep_the_arm_within_its_limits(arm):
    arm.start('plant_sim', 'velocity_controller', 'vibration_damping', 'mpc_planner')
    arm.wait_samples(500)
    t0 = arm.mark()
    arm.send_goal(GOAL)
    arm.watch(0.5)
    hogs = _hogs(2)
    try:
        arm.watch(4.0)
    finally:
        _end(hogs)
    assert arm.wait_reached(GOAL, 0.02), 'goal not reached after the hogs'
    w = arm.window(t0)
    assert w.peak_speed <= PLANNER_SPEED + SPEED_MARGIN, w.peak_text()
    arm.row('two CPU hogs for 4 s mid-move (sim time slows)', w, 'goal reached')


def _overloaded(arm) -> bool:
    """The plant reports sim time lagging wall time (late answers held, or samples skipped)."""
    for msg in arm.status[-20:]:
        for e in cv.read_status(msg):
            if e.name == 'plant_sim' and float(e.values.get('sim_lag_s', '0')) > 0.05:
                return True
    return False


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM])
def test_an_overloaded_fifo_graph_stops_within_seconds(arm, sig):
    if not hasattr(os, 'sched_setscheduler'):
        pytest.skip('no SCHED_FIFO on this platform')
    # 5 kHz sensors through a controller: more than either process keeps up with, both at
    # SCHED_FIFO 50 (without CAP_SYS_NICE they run normally and the test still holds)
    arm.start('plant_sim', 'velocity_controller', plant_sim=dict(
        thread_priority=50, sensor_rate=5000.0, internal_rate=5000.0),
        velocity_controller=dict(thread_priority=50))
    assert arm.wait(lambda: _overloaded(arm), 60), 'the graph never reported an overload'
    children = [arm.children[n] for n in ('plant_sim', 'velocity_controller')]
    for child in children:
        os.kill(child.proc.pid, sig)
    for child in children:      # the stop guard ends each within its 3 s deadline
        child.proc.wait(timeout=STOP_WITHIN_S)
