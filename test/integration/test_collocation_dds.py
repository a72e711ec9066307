"""The [Liang2024] collocation move over real DDS, as a user runs it: the nodes of scenario
ind6_line_collocation (plant_sim in `realtime`, velocity_controller), each its own process;
`flexarm execute` of the collocation re-plan of the P1 -> P2 line with --record, then
`flexarm report` on the bag shows the flange IMU's channels."""
from __future__ import annotations

import sys

import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.plan_collocation import plan_collocation_move, plan_line_move
from flexarm_nodes.offline.trajectory_file import save
from flexarm_nodes.planning.collocation import CollocationSettings
from flexarm_nodes.scenarios.schema import load_scenario

pytestmark = pytest.mark.ros
WALL_S = 120.0


def cli(procs, name, *argv):
    return procs.start(name, [sys.executable, '-m', 'flexarm_nodes.cli.main',
                              *map(str, argv)])


def finished(procs, probe, child, name):
    assert probe.spin_until(lambda: child.proc.poll() is not None, WALL_S), f'{name} hung'
    return child.proc.returncode, procs.log_text(name)


def test_the_collocation_move_runs_over_dds_and_reports_the_flange_imu(procs, probe,
                                                                       tmp_path):
    sc = load_scenario('ind6_line_collocation')
    for entry in sc.nodes:
        procs.start_node(entry.name, entry.node, params=sc.node_params(entry))
    plant = build_plant('ind6')
    line = plan_line_move(plant, 'ind6', sc.start_q, (1317.0, 0.0, 294.0), 200.0, 0.5, 0.01)
    col, res = plan_collocation_move(plant, line, CollocationSettings())
    assert res.status == 'ok'
    f = save(tmp_path / 'col.yaml', col, plant)
    assert probe.spin_until(lambda: len(probe.msgs['joint_states']) > 10, WALL_S)
    bag = tmp_path / 'bag'
    rc, log = finished(procs, probe, cli(procs, 'ex', 'execute', f, '--record', bag,
                                         '--discovery-timeout', 60), 'ex')
    assert rc == 0, log
    assert 'trajectory accepted: 415 points, 4.14 s' in log
    goal = np.asarray(col.trajectory.positions[-1])
    assert probe.spin_until(lambda: np.max(np.abs(np.asarray(
        probe.msgs['joint_states'][-1].position) - goal)) < 5e-3, 30)
    rc, log = finished(procs, probe, cli(procs, 'rep', 'report', bag), 'rep')
    assert rc == 0, log
    rows = {ln.split('|')[1].strip(): ln for ln in log.splitlines() if ln.startswith('| tip')}
    assert set(rows) == {'tip_accel.x', 'tip_accel.y', 'tip_accel.z'}, log
    # the tool points down: the flange x axis reads gravity's specific force
    assert abs(float(rows['tip_accel.x'].split('|')[5]) + 9.81) < 0.1, rows
