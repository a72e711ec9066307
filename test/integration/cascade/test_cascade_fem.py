"""(c) fem_link over DDS in lockstep ([DelayKF] §5.4): a two-tone hub torque at the first two
free resonances (published by the test as motor_effort, unknown to the estimator); estimator
+ vibration_damping lqr_hybrid in their own processes drive the PZT. The RMS ratio of the tip
acceleration, lqr_hybrid vs off, with and without the Moore–Penrose feed-forward."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_nodes.control.closed_loop import rms_ratio

from .conftest import reset, run_until, series, start_excited_fem_plant

pytestmark = pytest.mark.ros

SIM_S = 2.0
MODEL = {'robot': 'fem_link', 'n_modes': 6, 'torque_input': 'unknown'}


def tip_accel(procs, probe, law: str, feedforward: bool = True) -> np.ndarray:
    procs.start_node('est', 'estimator', params={
        **MODEL, 'lockstep': True, 'strain_noise_std': 0.05, 'accel_noise_std': 0.02,
        'disturbance_rate_std': 0.5})
    procs.start_node('vd', 'vibration_damping', params={
        **MODEL, 'law': law, 'lqr_q0': 1e10, 'lqr_r': 1.0,
        'feedforward': feedforward})
    start_excited_fem_plant(procs, probe, SIM_S)
    run_until(probe, SIM_S, key='tip_accel')
    t, a = series(probe.msgs['tip_accel'], 'accel', 1)

    def nis():
        for m in reversed(probe.msgs['status']):
            for e in cv.read_status(m):
                if e.name == 'estimator' and int(e.values.get('nis_samples', 0)) > 0:
                    return e.values
        return None
    if law != 'off':
        # the lockstep loop runs through the estimator, so it saw every sample: NIS is
        # monitored on status (with `off` the estimator is outside the loop, which may finish
        # before all its subscriptions are matched)
        assert probe.spin_until(lambda: nis() is not None, 30)
        assert float(nis()['nis_mean']) > 0 and int(nis()['ignored_total']) == 0
    reset(procs, probe)
    assert t[0] == 0.0 and np.all(np.abs(np.diff(t) - 0.002) < 1e-9)   # every sample
    return a[t >= 0.5]


def test_lqr_hybrid_cuts_tip_acceleration_rms(procs, probe):
    off = tip_accel(procs, probe, 'off')
    fb = tip_accel(procs, probe, 'lqr_hybrid', feedforward=False)
    hybrid = tip_accel(procs, probe, 'lqr_hybrid', feedforward=True)
    r_fb, r_h = rms_ratio(fb, off), rms_ratio(hybrid, off)
    print(f'RMS ratio tip accel: LQR {100 * r_fb:.1f} %, hybrid {100 * r_h:.1f} %')
    assert r_fb < 0.3 and r_h < 0.3
