"""Kalman filter: steady-state gain = dual Riccati solution; a constant torque is estimated
within 5 %; exact with an input delay; NIS consistent ([DelayKF] §3)."""
import numpy as np
import pytest
import scipy.linalg

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.estimation.errors import EstimatorConfigError
from flexarm_nodes.estimation.kalman import DisturbanceKalman, KalmanSettings
from flexarm_nodes.estimation.modal import discretize, modal_model

from ...support.reference_plant import LinearModelPlant, hub_beam_model

DT = 0.002


def make(h=0, std=(0.5, 0.05), rate=0.05, process=1e-6):
    dm = discretize(modal_model(hub_beam_model()), DT)
    s = KalmanSettings(process_std=process, disturbance_rate_std=rate, measurement_std=std)
    return dm, DisturbanceKalman(dm, s, delayed_inputs=[1], h=h)


def test_steady_state_gain_equals_dual_riccati_solution():
    dm, kf = make()
    rng = np.random.default_rng(0)
    for _ in range(3000):
        kf.step(rng.normal(size=2) * 0.1, np.zeros(2))
    F, H, Q, R = kf.F, kf.H, kf.Q, kf.R
    P = scipy.linalg.solve_discrete_are(F.T, H.T, Q, R)     # a-priori covariance
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
    assert kf.gain == pytest.approx(K, rel=1e-6, abs=1e-12)


def test_constant_unknown_torque_estimated_within_5_percent_after_1_s():
    """0.1 N·m acts on the hub unannounced; f̂ is within 5 % of it 1 s later (and stays)."""
    dm, kf = make()
    plant = LinearModelPlant(hub_beam_model())
    rng = np.random.default_rng(3)
    wrench = [Wrench('link1', np.zeros(3), np.array([0.0, 0.0, 0.1]))]
    errs = []
    u_prev = np.zeros(2)
    for k in range(int(2.0 / DT)):
        plant.step(DT, np.zeros(1), np.zeros(1), wrench if k * DT >= 0.2 else ())
        y = np.array([plant.strain()[0], plant.tip_acceleration()[1]])
        y = y + rng.normal(size=2) * np.array([0.5, 0.05])
        est = kf.step(y, u_prev)
        if k * DT >= 1.2:
            errs.append(abs(est.f[0] - 0.1) / 0.1)
    assert max(errs) < 0.05


def _delay_run(h_filter):
    dm, kf = make(h=h_filter, std=(1e-3, 1e-4))
    plant = LinearModelPlant(hub_beam_model(), voltage_limit=np.inf)
    rng = np.random.default_rng(5)
    pending = [np.zeros(1)] * 3
    err, ref = [], []
    for k in range(1500):
        V = rng.normal(size=1) * 40
        pending.append(V)
        plant.step(DT, np.zeros(1), pending.pop(0))   # the plant delays the PZT input by 3
        y = np.array([plant.strain()[0], plant.tip_acceleration()[1]])
        est = kf.step(y, np.concatenate([[0.0], V]))    # V: computed for the last interval
        if k > 500:
            eta_hat = dm.model.shapes[1:] @ est.x[:2]
            err.append(eta_hat - plant.x[1:3])
            ref.append(plant.x[1:3])
    return np.sqrt(np.mean(np.square(err))) / np.sqrt(np.mean(np.square(ref)))


def test_delayed_pzt_input_is_accounted_exactly():
    """The plant applies the PZT voltage 3 samples late; the delay-free filter tracks its
    elastic state within 1 %, a filter that ignores the delay does not."""
    assert _delay_run(3) < 1e-3
    assert _delay_run(0) > 0.01


def test_nis_is_consistent_on_matched_noise():
    dm, kf = make(std=(0.5, 0.05), rate=1e-6, process=1e-9)
    plant = LinearModelPlant(hub_beam_model())
    rng = np.random.default_rng(7)
    for _ in range(3000):
        plant.step(DT, np.zeros(1), np.zeros(1))
        y = np.array([plant.strain()[0], plant.tip_acceleration()[1]])
        kf.step(y + rng.normal(size=2) * np.array([0.5, 0.05]), np.zeros(2))
    s = kf.nis.summary()
    assert s.consistent and 1.5 < s.mean < 2.5


def test_measurement_noise_must_match_channels():
    dm = discretize(modal_model(hub_beam_model()), DT)
    with pytest.raises(EstimatorConfigError, match='2 positive values'):
        DisturbanceKalman(dm, KalmanSettings(measurement_std=(1.0, 2.0, 3.0)))


def test_frozen_steady_state_gain_gives_the_full_recursions_estimates():
    """Once P has converged the filter keeps K and S fixed: same estimates, same NIS."""
    dm = discretize(modal_model(hub_beam_model()), DT)

    def filt(tol):
        s = KalmanSettings(process_std=1e-6, disturbance_rate_std=0.05,
                           measurement_std=(0.5, 0.05), steady_state_tol=tol)
        return DisturbanceKalman(dm, s, delayed_inputs=[1], h=2)
    full, lean = filt(0.0), filt(1e-12)
    rng = np.random.default_rng(5)
    worst = 0.0
    for _ in range(6000):
        y, u = rng.normal(size=2) * np.array([0.5, 0.05]), rng.normal(size=2) * 0.1
        a, b = full.step(y, u), lean.step(y, u)
        scale = max(np.max(np.abs(a.x)), np.max(np.abs(a.f)), 1e-30)
        worst = max(worst, np.max(np.abs(a.x - b.x)) / scale, np.max(np.abs(a.f - b.f)) / scale)
        assert b.nis == pytest.approx(a.nis, rel=1e-6, abs=1e-9)
    assert full.steady_since is None
    assert lean.steady_since is not None and lean.steady_since < 6000
    assert worst < 1e-8
    lean.reset()
    assert lean.steady_since is None        # a reset restarts the covariance recursion
