"""`flexarm bringup SCENARIO --record --until-reached` end to end: the [EAMPC] stack
(plant_sim lockstep, vibration_damping, velocity_controller, mpc_planner, recorder) as real
processes over DDS, a short goal, then `flexarm report` on the recorded bag."""
from __future__ import annotations

import sys

import pytest
import yaml

pytestmark = pytest.mark.ros


def flexarm(*args: str) -> list[str]:
    return [sys.executable, '-m', 'flexarm_nodes.cli.main', *args]


def short_experiment(tmp_path):
    """tudora_exp3 (initial plane-1 hit) with a short goal: joint 1 moves 0.4 rad."""
    from flexarm_nodes.scenarios.schema import scenario_file

    data = yaml.safe_load(scenario_file('tudora_exp3').read_text())
    data['name'] = 'short_exp3'
    q = list(data['start']['q'])
    data['goals'] = [{'at': 0.0, 'q': [q[0] + 0.4, q[1], q[2]]}]
    path = tmp_path / 'short_exp3.yaml'
    path.write_text(yaml.safe_dump(data))
    return path


def test_bringup_records_until_the_goal_is_reached_and_the_report_reads_the_bag(procs,
                                                                                tmp_path):
    from flexarm_nodes.bag.reader import BagReader
    from flexarm_nodes.cli.bag_series import load_run
    from flexarm_nodes.scenarios.comparison import goal_run_figures

    out = tmp_path / 'run'
    child = procs.start('bringup', flexarm(
        'bringup', str(short_experiment(tmp_path)), '--record', '--until-reached',
        '--timeout', '150', '--settle', '0.5', '--param', 'mpc_planner.beta=0',
        '--out', str(out)))
    assert child.proc.wait(timeout=200) == 0, procs.log_text('bringup')
    text = procs.log_text('bringup')
    assert 'goal reached' in text and 'recorder (0)' in text
    reader = BagReader(out / 'bag')  # finalised: metadata.yaml, summary, chunk CRCs
    counts = {k.rsplit('/', 1)[-1]: v for k, v in reader.metadata.counts.items()}
    assert counts['joint_states'] > 100 and counts['strain'] > 100
    assert counts['motor_effort'] > 100 and counts['velocity_reference'] > 5
    figs = goal_run_figures(load_run(out / 'bag'))
    assert figs.time_to_reach_s is not None and 0.5 < figs.time_to_reach_s < 10.0
    assert figs.f11_peak < 0.05  # β = 0 from --param: q2 stays at -π/2
    rep = procs.start('report', flexarm('report', str(out / 'bag'), '--out',
                                        str(tmp_path / 'report'), '--threshold', '5'))
    assert rep.proc.wait(timeout=120) == 0, procs.log_text('report')
    assert (tmp_path / 'report' / 'report.md').is_file()
    assert list((tmp_path / 'report').glob('*.png'))
