"""`flexarm identify-dynamics` over real DDS, as a user runs it: the excitation file,
`flexarm execute FILE --record DIR` against plant_sim(ind6) + velocity_controller in
lockstep (each its own process), then the identification from the recorded bag."""
from __future__ import annotations

import re
import sys

import pytest

from flexarm_nodes.identification.identified_model import load

pytestmark = pytest.mark.ros
WALL_S = 180.0          # wall seconds any wait may take on a loaded host
P1 = [0.0, 0.3673, 1.0534, 0.0, 0.1501, 0.0]


def run_cli(procs, probe, name, *argv):
    child = procs.start(name, [sys.executable, '-m', 'flexarm_nodes.cli.main',
                               *map(str, argv)])
    assert probe.spin_until(lambda: child.proc.poll() is not None, WALL_S), f'{name} hung'
    return child.proc.returncode, procs.log_text(name)


def test_excitation_execute_record_identify(procs, probe, tmp_path):
    exc = tmp_path / 'exc.yaml'
    rc, log = run_cli(procs, probe, 'exc', 'identify-dynamics', '--excitation-out', exc,
                      '--periods', 1, '--iterations', 10)
    assert rc == 0, log
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'ind6', 'clock_mode': 'lockstep', 'initial_q': P1, 'marker_rate': 0.0})
    procs.start_node('vc', 'velocity_controller', params={'robot': 'ind6', 'lockstep': True})
    assert probe.spin_until(lambda: len(probe.msgs['joint_states']) > 10, WALL_S)
    bag = tmp_path / 'bag'
    rc, log = run_cli(procs, probe, 'ex', 'execute', exc, '--record', bag, '--use-sim-time',
                      '--settle-timeout', 2, '--discovery-timeout', 60)
    assert rc == 0, log
    assert f'recorded: {bag}' in log
    out = tmp_path / 'model.yaml'
    rc, log = run_cli(procs, probe, 'id', 'identify-dynamics', bag, '--out', out,
                      '--compare-robot')
    assert rc == 0, log
    assert 'physically consistent' in log and 'warning' not in log, log
    median = float(re.search(r'base parameters median ([0-9.]+) %', log).group(1))
    print(log)
    assert median < 2.0                       # the simulated arm's parameters come back
    assert load(out).method == 'consistent'
