"""inner_cascade: the cascade nodes composed into one process change nothing but the layout.

fem_link in lockstep with the [DelayKF] two-tone hub torque (published by the test), estimator
+ vibration_damping (lqr_hybrid): once as two processes, once as one inner_cascade process
with per-node parameters. Lockstep runs are deterministic, so the tip acceleration must be
the same sample for sample."""
from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_nodes.runtime.launcher import composed_argv, node_argv

from .conftest import reset, run_until, series, start_excited_fem_plant

pytestmark = pytest.mark.ros

SIM_S = 1.0
MODEL = {'robot': 'fem_link', 'n_modes': 6, 'torque_input': 'unknown'}
NODES = {
    'estimator': {**MODEL, 'lockstep': True, 'strain_noise_std': 0.05,
                  'accel_noise_std': 0.02, 'disturbance_rate_std': 0.5},
    'vibration_damping': {**MODEL, 'law': 'lqr_hybrid', 'lqr_q0': 1e10, 'lqr_r': 1.0},
}


def tip_accel(procs, probe, composed: bool, tmp_path) -> np.ndarray:
    if composed:
        procs.start('cascade', composed_argv(NODES, tmp_path / 'cascade.yaml'))
    else:
        for name, params in NODES.items():
            procs.start(name, node_argv(name, params))
    start_excited_fem_plant(procs, probe, SIM_S)
    run_until(probe, SIM_S, key='tip_accel')

    def reporting():
        names = {e.name for m in probe.msgs['status'] for e in cv.read_status(m)}
        return {'estimator', 'vibration_damping'} <= names
    assert probe.spin_until(reporting, 30)      # both nodes report on status, composed or not
    t, a = series(probe.msgs['tip_accel'], 'accel', 1)
    reset(procs, probe)
    assert t[0] == 0.0 and np.all(np.abs(np.diff(t) - 0.002) < 1e-9)
    return a


def test_composed_cascade_reproduces_the_separate_processes(procs, probe, tmp_path):
    apart = tip_accel(procs, probe, False, tmp_path)
    together = tip_accel(procs, probe, True, tmp_path)
    assert len(apart) == len(together) == round(SIM_S / 0.002) + 1
    assert np.array_equal(apart, together)
    assert np.max(np.abs(apart)) > 0


def test_unknown_component_exits_2_naming_the_choices(procs):
    child = procs.start('cascade', node_argv('inner_cascade', args=('--nodes', 'estimater')))
    assert child.proc.wait(timeout=60) == 2
    text = procs.log_text('cascade')
    assert "--nodes 'estimater'" in text and 'estimator, vibration_damping' in text
    assert 'Traceback' not in text


def test_help_lists_the_components():
    out = subprocess.run([sys.executable, '-m', 'flexarm_nodes.nodes.inner_cascade', '--help'],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and 'velocity_controller' in out.stdout
