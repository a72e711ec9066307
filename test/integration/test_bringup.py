"""`flexarm bringup` and `flexarm demo` as real processes over DDS."""
from __future__ import annotations

import signal
import sys

import pytest

from flexarm_msgs_py import convert as cv

pytestmark = pytest.mark.ros


def flexarm(*args: str) -> list[str]:
    return [sys.executable, '-m', 'flexarm_nodes.cli.main', *args]


def test_bringup_runs_the_scenario_nodes_and_sends_its_disturbance(procs, probe, tmp_path):
    out = tmp_path / 'run'
    child = procs.start('bringup', flexarm('bringup', 'piezo_link_plant_only', '--duration',
                                           '60', '--out', str(out)))

    def disturbed():
        for msg in probe.msgs['status']:
            if int(cv.read_status(msg)[0].values.get('disturbances', '0')) >= 1:
                return True
        return False

    assert probe.spin_until(lambda: len(probe.msgs['joint_states']) > 50, 30)
    assert probe.spin_until(disturbed, 30)
    child.proc.send_signal(signal.SIGINT)  # Ctrl-C: stop every node, exit 0
    assert child.proc.wait(timeout=30) == 0
    assert 'stopped: plant_sim' in procs.log_text('bringup')
    assert (out / 'logs' / 'plant_sim.log').is_file() and (out / 'scenario.yaml').is_file()


def test_bringup_bad_scenario_is_exit_2_one_line(procs, tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('robot: piezo_link\nduration: 1\nnodes: []\n')
    child = procs.start('bringup', flexarm('bringup', str(bad)))
    assert child.proc.wait(timeout=60) == 2
    lines = [ln for ln in procs.log_text('bringup').splitlines() if ln.strip()]
    assert len(lines) == 1 and 'bad.yaml: nodes' in lines[0]


def test_bringup_reports_a_node_refusing_its_parameter_with_exit_2(procs, tmp_path):
    sc = tmp_path / 'failing.yaml'
    sc.write_text('robot: piezo_link\nduration: 30\nnodes:\n  - node: plant_sim\n'
                  '    params: {sensor_rate: 0.5}\n')
    child = procs.start('bringup', flexarm('bringup', str(sc), '--out', str(tmp_path / 'o')))
    assert child.proc.wait(timeout=60) == 2
    assert 'sensor_rate = 0.5 out of range' in procs.log_text('bringup')


def test_demo_runs_plant_sim_over_dds(procs):
    child = procs.start('demo', flexarm('demo', '--quick', '--robot', 'piezo_link',
                                        '--sim-seconds', '1'))
    assert child.proc.wait(timeout=120) == 0
    text = procs.log_text('demo')
    assert 'plant_sim node over DDS' in text and 'exit code 0' in text
    assert 'FAILED' not in text
