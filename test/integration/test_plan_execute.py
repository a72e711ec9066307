"""`flexarm plan` → `flexarm execute` over real DDS, as a user runs them: plant_sim and
velocity_controller for piezo_link in `realtime`, each its own process, the two commands as
subprocesses; the probe watches joint_states independently."""
from __future__ import annotations

import signal
import sys

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv

pytestmark = pytest.mark.ros
WALL_S = 120.0          # wall seconds any wait may take on a loaded host
GOAL = 1.5708


def cli(procs, name, *argv):
    return procs.start(name, [sys.executable, '-m', 'flexarm_nodes.cli.main',
                              *map(str, argv)])


def finished(procs, probe, child, name):
    assert probe.spin_until(lambda: child.proc.poll() is not None, WALL_S), f'{name} hung'
    return child.proc.returncode, procs.log_text(name)


def hub(probe) -> tuple[float, float]:
    """(stamp [s], hub position [rad]) of the probe's newest joint_states."""
    m = probe.msgs['joint_states'][-1]
    return cv.stamp_to_ns(m.header.stamp) / 1e9, float(m.position[0])


def positions_since(probe, k0: int) -> np.ndarray:
    return np.array([m.position[0] for m in probe.msgs['joint_states'][k0:]])


def plan(procs, probe, out, *argv):
    rc, log = finished(procs, probe, cli(procs, 'plan', 'plan', 'quintic', '--robot',
                                         'piezo_link', *argv, '--out', out), 'plan')
    assert rc == 0, log
    return out


@pytest.fixture
def arm(procs, probe):
    procs.start_node('plant', 'plant_sim', params={'robot': 'piezo_link', 'marker_rate': 0.0})
    procs.start_node('vc', 'velocity_controller', params={'robot': 'piezo_link'})
    assert probe.spin_until(lambda: len(probe.msgs['joint_states']) > 10, WALL_S)
    return probe


def test_plan_then_execute_reaches_the_goal_and_reports_settling(procs, arm, tmp_path):
    f = plan(procs, arm, tmp_path / 'quintic.yaml', '--from', 0, '--to', GOAL, '--duration',
             0.5)
    bag = tmp_path / 'bag'
    rc, log = finished(procs, arm, cli(procs, 'ex', 'execute', f, '--record', bag,
                                       '--discovery-timeout', 60), 'ex')
    assert rc == 0, log
    assert 'trajectory accepted: 51 points, 0.5 s' in log
    assert 'move [##############################] 100/100' in log
    settle = next(ln for ln in log.splitlines() if ln.startswith('settling time '))
    assert 's after the move' in settle and 'residual peak' in settle and 'µε' in settle
    assert f'recorded: {bag}' in log and (bag / 'metadata.yaml').is_file()
    assert arm.spin_until(lambda: abs(hub(arm)[1] - GOAL) < 2e-3, 30), hub(arm)


def test_a_malformed_file_or_another_start_is_exit_2_and_nothing_moves(procs, arm,
                                                                       tmp_path):
    good = plan(procs, arm, tmp_path / 'q.yaml', '--from', 0, '--to', 1.0, '--duration', 0.5)
    bad = tmp_path / 'bad.yaml'
    bad.write_text(good.read_text().replace('positions: [0.0]', 'positions: [.nan]', 1))
    elsewhere = plan(procs, arm, tmp_path / 'far.yaml', '--from', 0.5, '--to', 1.0,
                     '--duration', 0.5)
    k0 = len(arm.msgs['joint_states'])
    t0, q0 = hub(arm)
    rc, log = finished(procs, arm, cli(procs, 'ex_bad', 'execute', bad), 'ex_bad')
    assert rc == 2 and 'trajectory.points[0].positions[0] = nan: expected a finite value' \
        in log and 'Traceback' not in log, log
    rc, log = finished(procs, arm, cli(procs, 'ex_far', 'execute', elsewhere,
                                       '--discovery-timeout', 60), 'ex_far')
    assert rc == 2 and 'the arm is at hub = ' in log and 'trajectory starts at 0.5000 rad' \
        in log and 'nothing sent' in log, log
    # half a second of plant time after both commands ended: still where it was
    t_end = hub(arm)[0] + 0.5
    assert arm.spin_until(lambda: hub(arm)[0] >= t_end, 30)
    assert np.max(np.abs(positions_since(arm, k0) - q0)) < 5e-3


def test_ctrl_c_during_the_move_holds_the_arm(procs, arm, tmp_path):
    f = plan(procs, arm, tmp_path / 'slow.yaml', '--from', 0, '--to', 1.5, '--duration', 4)
    ex = cli(procs, 'ex', 'execute', f, '--discovery-timeout', 60)
    assert arm.spin_until(lambda: 'trajectory accepted' in procs.log_text('ex'), WALL_S), \
        procs.log_text('ex')
    assert arm.spin_until(lambda: hub(arm)[1] > 0.2, 30)       # moving
    ex.proc.send_signal(signal.SIGINT)
    rc, log = finished(procs, arm, ex, 'ex')
    assert rc == 130 and 'interrupted: hold sent, the arm stops at hub = ' in log, log
    stop = float(log.split('the arm stops at hub = ')[1].split()[0])
    assert 0.2 < stop < 1.3
    t_end = hub(arm)[0] + 1.5                                 # longer than the hold
    assert arm.spin_until(lambda: hub(arm)[0] >= t_end, 30)
    k = len(arm.msgs['joint_states'])
    t_later = hub(arm)[0] + 0.5
    assert arm.spin_until(lambda: hub(arm)[0] >= t_later, 30)
    held = positions_since(arm, k)
    assert np.ptp(held) < 2e-3 and abs(held[-1] - stop) < 0.02  # at rest near the hold point


def test_execute_without_a_controller_is_exit_1(procs, probe, tmp_path):
    procs.start_node('plant', 'plant_sim', params={'robot': 'piezo_link', 'marker_rate': 0.0})
    f = plan(procs, probe, tmp_path / 'q.yaml', '--from', 0, '--to', 1.0, '--duration', 0.5)
    assert probe.spin_until(lambda: len(probe.msgs['joint_states']) > 10, WALL_S)
    rc, log = finished(procs, probe, cli(procs, 'ex', 'execute', f, '--discovery-timeout', 3),
                       'ex')
    assert rc == 1, log
    assert 'flexarm execute: no velocity_controller reading /flexarm/trajectory_command ' \
        'within 3 s' in log


def test_tudora3_three_joints_planned_and_executed(procs, probe, tmp_path):
    procs.start_node('plant', 'plant_sim', params={'robot': 'tudora3', 'marker_rate': 0.0})
    procs.start_node('vc', 'velocity_controller', params={'robot': 'tudora3'})
    goal = [0.3, -0.2, 0.4]
    rc, log = finished(procs, probe, cli(procs, 'plan', 'plan', 'shaped', '--robot', 'tudora3',
                                         '--from', 0, 0, 0, '--to', *goal, '--duration', 1.5,
                                         '--out', tmp_path / 't.yaml'), 'plan')
    assert rc == 0 and 'shaper ZVD*ZVD: 9 impulses' in log, log   # modes merged (< 5 %)
    rc, log = finished(procs, probe, cli(procs, 'ex', 'execute', tmp_path / 't.yaml',
                                         '--discovery-timeout', 60), 'ex')
    assert rc == 0, log
    assert 'settling time ' in log and '< 2.5 µε' in log and 'residual peak' in log
    final = next(ln for ln in log.splitlines() if ln.startswith('final position: '))
    errors = [float(part.split('error ')[1].split()[0]) for part in final.split('), ')]
    assert len(errors) == 3 and max(abs(e) for e in errors) < 2.0       # mrad
