"""LQR gain equals the discrete Riccati solution; Moore–Penrose feed-forward ([DelayKF] §4)."""
import numpy as np
import pytest
import scipy.linalg

from flexarm_nodes.control.damping import DampingInput
from flexarm_nodes.control.errors import ControlConfigError, DesignError
from flexarm_nodes.control.lqr import delay_design, dlqr, feedforward_gain, feedforward_residual
from flexarm_nodes.control.lqr_hybrid import LqrHybrid
from flexarm_nodes.estimation.delay_free import DelayFreeTransform
from flexarm_nodes.estimation.modal import discretize, modal_model

from ...support.reference_plant import hub_beam_model


def test_gain_equals_riccati_solution():
    dm = discretize(modal_model(hub_beam_model()), 0.002)
    G = dm.Gamma_u[:, 1:]
    Q, R = 1e8 * np.eye(4), np.eye(1)
    K, P = dlqr(dm.Phi, G, Q, R)
    P_ref = scipy.linalg.solve_discrete_are(dm.Phi, G, Q, R)
    K_ref = np.linalg.inv(R + G.T @ P_ref @ G) @ G.T @ P_ref @ dm.Phi
    assert np.allclose(P, P_ref, rtol=1e-9)
    assert np.allclose(K, K_ref, rtol=1e-9)
    # Riccati residual and closed-loop stability
    res = dm.Phi.T @ P @ dm.Phi - P + Q - dm.Phi.T @ P @ G @ K
    assert np.max(np.abs(res)) < 1e-6 * np.max(np.abs(P))
    assert np.max(np.abs(np.linalg.eigvals(dm.Phi - G @ K))) < 1.0


def test_uncontrollable_unstable_mode_is_a_design_error():
    with pytest.raises(DesignError, match='Riccati'):
        dlqr(np.diag([1.2, 0.5]), np.array([[0.0], [1.0]]), np.eye(2), np.eye(1))


def test_feedforward_is_minimum_norm_least_squares():
    rng = np.random.default_rng(1)
    Gb, Gf = rng.normal(size=(4, 1)), rng.normal(size=(4, 1))
    Kf = feedforward_gain(Gb, Gf)
    assert Kf == pytest.approx(np.linalg.lstsq(Gb, Gf, rcond=None)[0])
    # no other gain leaves a smaller residual
    for d in (-1e-3, 1e-3):
        assert np.linalg.norm(Gf - Gb @ Kf) <= np.linalg.norm(Gf - Gb @ (Kf + d))


def test_feedforward_residual_is_the_sine_of_the_angle_between_the_inputs():
    G = np.array([[1.0], [0.0], [0.0]])
    for angle in (0.0, np.pi / 6, np.pi / 4, np.pi / 2):
        F = 3.0 * np.array([[np.cos(angle)], [np.sin(angle)], [0.0]])
        assert feedforward_residual(G, F) == pytest.approx(np.sin(angle), abs=1e-12)
    assert feedforward_residual(G, np.zeros((3, 1))) == 0.0
    # two actuators spanning the disturbance's input cancel it entirely
    G2 = np.array([[1.0, 0.0], [0.0, 1.0], [0.0, 0.0]])
    assert feedforward_residual(G2, np.array([[0.3], [-2.0], [0.0]])) == pytest.approx(0.0)


def test_hybrid_law_uses_delay_free_state_and_saturates():
    dm = discretize(modal_model(hub_beam_model()), 0.002)
    law = LqrHybrid(dm, n_joints=1, q0=1e8, r=1.0, h=3, voltage_limit=150.0)
    T = DelayFreeTransform(dm.Phi, dm.Gamma_u[:, 1:], 3)
    assert law.delay.Gamma_bar == pytest.approx(T.Gamma_bar)
    x = np.array([1e-5, 0, 0, 0])
    u0 = law.step(0, 0.002, DampingInput(modal_state=x, disturbance=np.zeros(1))).pzt
    assert u0 == pytest.approx(np.clip(-law.K @ x, -150, 150))
    # next step: z = x + S(u history)
    u1 = law.control(x, np.zeros(1))
    z = T.to_delay_free(x, [np.zeros(1), np.zeros(1), u0])
    assert u1 == pytest.approx(np.clip(-law.K @ z, -150, 150))
    huge = law.control(np.array([1.0, 0, 0, 0]), np.zeros(1))
    assert abs(huge[0]) == 150.0


def test_predicted_cost_is_the_delay_free_design_shifted_by_h():
    """Q on x̂_{k+h} = Φ^h z: K_h = K_0 Φ^h, P_h = (Φ^h)ᵀ P_0 Φ^h, eig(Φ − Γ̄K_h) =
    eig(Φ − ΓK_0), K_f = Γ⁺Φ^hΓ_f; Q on z itself (delay_free) is another design."""
    dm = discretize(modal_model(hub_beam_model()), 0.002)
    G, Gf = dm.Gamma_u[:, 1:], dm.Gamma_f
    Q, R = 1e8 * np.eye(4), np.eye(1)
    K0, P0, Kf0 = delay_design(dm.Phi, G, Gf, 0, Q, R, 'predicted')
    assert K0 == pytest.approx(dlqr(dm.Phi, G, Q, R)[0], rel=1e-9)
    assert Kf0 == pytest.approx(feedforward_gain(G, Gf))
    h = 3
    Gb = DelayFreeTransform(dm.Phi, G, h).Gamma_bar
    Ph = np.linalg.matrix_power(dm.Phi, h)
    K, P, Kf = delay_design(dm.Phi, Gb, Gf, h, Q, R, 'predicted')
    assert np.allclose(K, K0 @ Ph, rtol=1e-6, atol=1e-9 * np.abs(K0).max())
    assert np.allclose(P, Ph.T @ P0 @ Ph, rtol=1e-6, atol=1e-9 * np.abs(P0).max())
    assert Kf == pytest.approx(np.linalg.pinv(G) @ Ph @ Gf)

    def poles(A):
        return np.sort_complex(np.linalg.eigvals(A))
    assert poles(dm.Phi - Gb @ K) == pytest.approx(poles(dm.Phi - G @ K0), abs=1e-8)
    Kz, _, _ = delay_design(dm.Phi, Gb, Gf, h, Q, R, 'delay_free')
    assert np.linalg.norm(Kz - K0 @ Ph) > 0.01 * np.linalg.norm(K0 @ Ph)
    with pytest.raises(ControlConfigError, match='lqr_cost'):
        delay_design(dm.Phi, Gb, Gf, h, Q, R, 'future')
