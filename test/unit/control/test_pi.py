"""PI velocity loop against closed forms ([EAMPC] §2)."""
import numpy as np
import pytest
from scipy import signal

from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.pi import PIVelocityLoop, gains_from_bandwidth


def test_constant_error_gives_proportional_plus_ramp():
    pi = PIVelocityLoop(kp=[2.0], ki=[10.0], torque_limit=[1e9])
    dt, e = 0.002, 0.3
    for k in range(50):
        tau = pi.update([e], [0.0], dt)
        assert tau[0] == pytest.approx(2.0 * e + 10.0 * e * (k + 1) * dt, rel=1e-12)


def test_step_response_of_inertia_matches_analytic():
    """J v̇ = τ with PI: V/R = (k_p s + k_i) / (J s² + k_p s + k_i)."""
    J = 0.05
    kp, ki = gains_from_bandwidth([J], 5.0, 0.7)
    pi = PIVelocityLoop(kp, ki, torque_limit=[1e9])
    dt, T = 1e-5, 0.5
    t = np.arange(0, T, dt)
    v, out = 0.0, []
    for _ in t:
        out.append(v)
        tau = pi.update([1.0], [v], dt)[0]
        v += dt * tau / J
    sys = signal.lti([kp[0], ki[0]], [J, kp[0], ki[0]])
    _, y = signal.step(sys, T=t)
    assert np.max(np.abs(np.array(out) - y)) < 2e-3


def test_bandwidth_gains_place_poles():
    kp, ki = gains_from_bandwidth([0.2], 10.0, 1.0)
    poles = np.roots([0.2, kp[0], ki[0]])
    assert np.allclose(np.abs(poles), 2 * np.pi * 10.0)


@pytest.mark.parametrize('mode', ['back_calculation', 'clamping'])
def test_torque_limited_and_integrator_bounded(mode):
    J, lim = 0.05, 0.2
    kp, ki = gains_from_bandwidth([J], 5.0, 1.0)
    pi = PIVelocityLoop(kp, ki, torque_limit=[lim], anti_windup=mode)
    unlimited = PIVelocityLoop(kp, ki, torque_limit=[1e9], anti_windup=mode)
    dt, v, vu = 1e-4, 0.0, 0.0
    peak_i = 0.0
    over, over_u = -np.inf, -np.inf
    for k in range(int(3.0 / dt)):
        ref = 5.0 if k * dt < 1.0 else 0.0
        tau = pi.update([ref], [v], dt)[0]
        assert abs(tau) <= lim + 1e-12
        v += dt * tau / J
        peak_i = max(peak_i, abs(pi.integral[0]))
        if k * dt > 1.0:
            over = max(over, v)
        tu = unlimited.update([ref], [vu], dt)[0]
        vu += dt * min(max(tu, -lim), lim) / J   # naive: saturate outside the controller
        if k * dt > 1.0:
            over_u = max(over_u, vu)
    assert peak_i < 2 * lim
    # after the reference drops, a wound-up integrator keeps accelerating; this one does not
    assert over < 4.1 < over_u
    assert abs(v) < 0.05


def test_bad_gains_rejected_with_reason():
    with pytest.raises(ControlConfigError, match='torque limits'):
        PIVelocityLoop([1.0], [1.0], [0.0])
    with pytest.raises(ControlConfigError, match='anti_windup'):
        PIVelocityLoop([1.0], [1.0], [1.0], anti_windup='magic')
