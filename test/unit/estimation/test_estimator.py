"""Estimator core on the shipped robots: tudora3 (clamped joints, relinearised) and fem_link
(torque-driven hub, unknown torque)."""
import numpy as np
import pytest

from flexarm_nodes.control.closed_loop import RunSpec, run_closed_loop
from flexarm_nodes.estimation.errors import EstimatorConfigError
from flexarm_nodes.estimation.estimator import EstimatorSettings, ModalEstimator
from flexarm_nodes.models.registry import build_plant
from flexarm_studies.paper_runs import fem_estimator_settings, fem_excitation


def test_tudora3_relinearisation_keeps_the_modal_state_aligned():
    plant = build_plant('tudora3')
    s = EstimatorSettings(joints='clamped', n_modes=2, use_accel=False, strain_noise_std=0.5)
    est = ModalEstimator(plant.linearize([0.0, 0.0, 0.0]), s)
    assert est.mode_names == ('mode1', 'mode2') and est.dist_names == ()
    rng = np.random.default_rng(0)
    for k in range(50):
        est.step(np.array([30.0 * np.sin(0.03 * k), 0.0]) + rng.normal(size=2), None,
                 joint_accel=np.zeros(3))
    x_before = est.last.x.copy()
    est.relinearize(plant.linearize([0.0, -0.05, 0.0]))     # nearby: same modes
    after = est.step(np.array([30.0 * np.sin(0.03 * 50), 0.0]), None, joint_accel=np.zeros(3))
    assert np.all(np.isfinite(after.x))
    # one step later the estimate continues from where it was (no sign flip, no reset)
    assert np.sign(after.x[0]) == np.sign(x_before[0])


def test_fem_link_unknown_hub_torque_is_tracked():
    plant = build_plant('fem_link')
    exc, _ = fem_excitation(plant)
    r = run_closed_loop(plant, RunSpec(duration=2.0, excitation=exc, pi_enabled=False))
    est = ModalEstimator(plant.linearize(), fem_estimator_settings())
    f_hat = [est.step(r.strain[k], r.accel[k], pzt=np.zeros(1)).f[0] for k in range(len(r.t))]
    f_true = np.array([exc(t)[0] for t in r.t])
    f_hat = np.array(f_hat)
    # a random walk follows the 7 + 24 Hz two-tone with a lag: within 15 % (RMS) once shifted
    # by the best lag, which is at most 6 samples (12 ms)
    errs = [np.sqrt(np.mean((f_hat[500 + lag:] - f_true[500:len(f_true) - lag]) ** 2))
            for lag in range(8)]
    assert min(errs) < 0.15 * np.sqrt(np.mean(f_true ** 2))
    assert int(np.argmin(errs)) <= 6


def test_settings_validated():
    with pytest.raises(EstimatorConfigError, match='torque_input'):
        ModalEstimator(build_plant('piezo_link').linearize(),
                       EstimatorSettings(torque_input='maybe'))
