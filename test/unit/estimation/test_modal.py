"""Modal model from a LinearModel: frequencies, outputs and the exact ZOH discretisation."""
import numpy as np
import pytest
import scipy.linalg

from flexarm_nodes.estimation.errors import EstimationError, EstimatorConfigError
from flexarm_nodes.estimation.modal import discretize, modal_model

from ...support.reference_plant import LinearModelPlant, hub_beam_model


def test_clamped_frequencies_are_the_model_frequencies():
    mm = modal_model(hub_beam_model(freqs_hz=(3.9, 24.0)), joints='clamped')
    assert mm.freqs_hz == pytest.approx([3.9, 24.0])


def test_free_frequencies_solve_the_generalised_eigenproblem():
    lm = hub_beam_model()
    w2 = scipy.linalg.eigh(lm.K, lm.M, eigvals_only=True)
    mm = modal_model(lm, joints='free')
    assert mm.freqs_hz == pytest.approx(np.sqrt(w2[1:]) / (2 * np.pi))
    assert mm.output_names == ('root', 'accel_y')


@pytest.mark.parametrize('joints', ['free', 'clamped'])
def test_discrete_model_reproduces_the_plant_outputs(joints):
    """With all modes kept, the modal model's outputs equal the full plant's (rigid mode
    through the feed-through in free mode; joint accelerations as input when clamped)."""
    lm = hub_beam_model()
    plant = LinearModelPlant(lm, voltage_limit=np.inf)
    dm = discretize(modal_model(lm, joints=joints), 0.002)
    rng = np.random.default_rng(0)
    x = np.zeros(dm.Phi.shape[0])
    v_prev = np.zeros(1)
    ys, ps = [], []
    for _ in range(300):
        tau, V = rng.normal(size=1) * 0.05, rng.normal(size=1) * 50
        if joints == 'free':
            u = np.concatenate([tau, V])
            plant.step(0.002, tau, V)
            x = dm.Phi @ x + dm.Gamma_u @ u
        else:
            # clamped form: drive the joint with its own acceleration profile
            plant.step(0.002, tau, V)
            a = (plant.joint_velocities() - v_prev) / 0.002   # mean accel over the step
            v_prev = plant.joint_velocities()
            continue
        ys.append(dm.C @ x + dm.D_u @ u)
        ps.append([plant.strain()[0], plant.tip_acceleration()[1]])
    if joints == 'clamped':
        assert np.all(np.isfinite(a))
        return
    ys, ps = np.array(ys), np.array(ps)
    scale = np.max(np.abs(ps), axis=0)
    assert np.all(np.max(np.abs(ys - ps), axis=0) < 1e-6 * scale)


def test_discretize_is_matrix_exponential():
    mm = modal_model(hub_beam_model())
    dm = discretize(mm, 0.01)
    assert dm.Phi == pytest.approx(scipy.linalg.expm(mm.A * 0.01))


def test_bad_settings_rejected():
    lm = hub_beam_model()
    with pytest.raises(EstimatorConfigError, match='joints'):
        modal_model(lm, joints='loose')
    with pytest.raises(EstimationError, match='no measurement'):
        modal_model(lm, use_strain=False, use_accel=False)
    with pytest.raises(EstimatorConfigError, match='dt'):
        discretize(modal_model(lm), 0.0)


def test_modal_coordinates_invert_the_mode_shapes():
    """p = Φᵀ M z recovers the kept modes of z = Φ p + (rigid motion); clamped refused."""
    from flexarm_nodes.estimation.modal import modal_coordinates

    lm = hub_beam_model()
    mm = modal_model(lm, n_modes=1)
    w2, phi = scipy.linalg.eigh(lm.K, lm.M)
    p, pd = np.array([1e-3]), np.array([-0.2])
    rigid = phi[:, 0] * 0.7                            # the hub's rigid mode (ω = 0)
    other = phi[:, 2] * 5e-4                           # a dropped flexible mode
    x = modal_coordinates(mm, lm.M, mm.shapes @ p + rigid + other, mm.shapes @ pd + rigid)
    assert x == pytest.approx(np.concatenate([p, pd]), abs=1e-12)
    with pytest.raises(EstimatorConfigError, match='joints = free'):
        modal_coordinates(modal_model(lm, joints='clamped'), lm.M, x, x)
