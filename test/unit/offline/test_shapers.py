"""Input shapers against their closed forms; residual vibration; convolution; shaping a
trajectory; bad specs rejected (flexarm_nodes/offline/shapers.py)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.models.linear_response import quintic
from flexarm_nodes.offline.errors import ShaperError
from flexarm_nodes.offline.shapers import (
    Shaper,
    apply,
    convolve,
    design,
    ei,
    residual,
    two_hump_ei,
    zv,
    zvd,
)

F = 2.5  # Hz


def _k_td(zeta):
    df = math.sqrt(1 - zeta * zeta)
    return math.exp(-zeta * math.pi / df), 1 / (F * df)


@pytest.mark.parametrize('zeta', [0.0, 0.05, 0.3])
def test_zv_impulses_are_the_closed_form(zeta):
    k, td = _k_td(zeta)
    s = zv(F, zeta)
    np.testing.assert_allclose(s.times, [0, td / 2], rtol=1e-12)
    np.testing.assert_allclose(s.amplitudes, np.array([1, k]) / (1 + k), rtol=1e-12)
    assert s.duration == pytest.approx(td / 2)


@pytest.mark.parametrize('zeta', [0.0, 0.05, 0.3])
def test_zvd_impulses_are_the_closed_form(zeta):
    k, td = _k_td(zeta)
    s = zvd(F, zeta)
    np.testing.assert_allclose(s.times, [0, td / 2, td], rtol=1e-12)
    np.testing.assert_allclose(s.amplitudes, np.array([1, 2 * k, k * k]) / (1 + k) ** 2,
                               rtol=1e-12)


def test_undamped_ei_and_two_hump_ei_are_the_closed_forms():
    v = 0.05
    s = ei(F, 0.0, v)
    np.testing.assert_allclose(s.amplitudes, [(1 + v) / 4, (1 - v) / 2, (1 + v) / 4])
    np.testing.assert_allclose(s.times, [0, 0.5 / F, 1 / F])
    x = (v * v * (math.sqrt(1 - v * v) + 1)) ** (1 / 3)
    a1 = (3 * x * x + 2 * x + 3 * v * v) / (16 * x)
    h = two_hump_ei(F, 0.0, v)
    np.testing.assert_allclose(h.amplitudes, [a1, 0.5 - a1, 0.5 - a1, a1])
    np.testing.assert_allclose(h.times, np.array([0, 0.5, 1, 1.5]) / F)


def test_damped_ei_matches_the_published_curve_fit():
    """Singhose's EI curve fit (V_tol = 5 %, the one Klipper uses), evaluated at ζ = 0.1:
    A_1 ≈ 0.3549, A_3 ≈ 0.1921, t_2 ≈ 0.5047 T_d, t_3 = T_d (fit accuracy ~1e-3)."""
    _k, td = _k_td(0.1)
    s = ei(F, 0.1)
    np.testing.assert_allclose(s.amplitudes[[0, 2]], [0.3549, 0.1921], atol=2e-3)
    np.testing.assert_allclose(s.times / td, [0, 0.5047, 1.0], atol=5e-3)


@pytest.mark.parametrize('make', [zv, zvd, two_hump_ei])
@pytest.mark.parametrize('zeta', [0.0, 0.02, 0.15])
def test_zero_residual_at_the_design_frequency(make, zeta):
    s = make(F, zeta)
    assert s.amplitudes.sum() == pytest.approx(1.0, abs=1e-12)
    assert np.all(s.amplitudes > 0)
    assert residual(s, F, zeta) < 1e-6
    assert residual(s, 1.3 * F, zeta) > 0.1


@pytest.mark.parametrize('zeta', [0.0, 0.05, 0.2, 0.4])
def test_ei_leaves_vtol_at_the_design_frequency_with_a_flat_top_and_zeros_either_side(zeta):
    s = ei(F, zeta, 0.05)
    assert residual(s, F, zeta) == pytest.approx(5.0, abs=1e-6)
    f = F * np.linspace(0.6, 1.4, 4001)
    v = residual(s, f, zeta)
    assert v[np.abs(f - F) < 0.01 * F].max() == pytest.approx(5.0, abs=1e-3)
    assert v[f < F].min() < 0.05 and v[f > F].min() < 0.05


def test_two_hump_ei_humps_reach_vtol_and_no_more_inside_them():
    s = two_hump_ei(F, 0.05, 0.05)
    f = F * np.linspace(0.7, 1.3, 6001)
    v = residual(s, f, 0.05)
    assert v.max() == pytest.approx(5.0, abs=1e-3)


def test_residual_of_a_single_impulse_is_100_percent_and_scalars_stay_scalars():
    one = Shaper('none', np.array([0.0]), np.array([1.0]))
    assert residual(one, 3.0, 0.1) == pytest.approx(100.0)
    assert isinstance(residual(one, 3.0, 0.1), float)
    assert residual(one, np.array([[1.0, 2.0]]), 0.0).shape == (1, 2)


def test_zv_convolved_with_itself_is_zvd_and_convolution_cancels_both_modes():
    z2 = convolve(zv(F, 0.05), zv(F, 0.05))
    ref = zvd(F, 0.05)
    np.testing.assert_allclose(z2.times, ref.times, atol=1e-12)
    np.testing.assert_allclose(z2.amplitudes, ref.amplitudes, atol=1e-12)
    two = convolve(zvd(F, 0.02), ei(4 * F, 0.05))
    assert two.duration == pytest.approx(zvd(F, 0.02).duration + ei(4 * F, 0.05).duration)
    assert residual(two, F, 0.02) < 1e-6
    # V of a convolution is the product of the factors' V: the ZVD's at 4F times EI's 5 %
    assert residual(two, 4 * F, 0.05) == pytest.approx(
        residual(zvd(F, 0.02), 4 * F, 0.05) * 5.0 / 100, rel=1e-6)
    assert two.modes == ((F, 0.02), (4 * F, 0.05))


@pytest.mark.parametrize('call, message', [
    (lambda: zv(0.0, 0.1), 'frequency 0.0 Hz must be finite and > 0'),
    (lambda: zvd(float('nan'), 0.1), 'frequency nan Hz'),
    (lambda: zv(2.0, 1.0), 'damping ratio 1.0 outside [0, 0.99]'),
    (lambda: ei(2.0, -0.1), 'damping ratio -0.1 outside [0, 0.4]'),
    (lambda: two_hump_ei(2.0, 0.25), 'damping ratio 0.25 outside [0, 0.2]'),
    (lambda: ei(2.0, 0.1, 0.5), 'vtol 0.5 outside [0.01, 0.1]'),
    (lambda: design('mzv', 2.0), "unknown shaper 'mzv'"),
    (lambda: Shaper('x', np.array([0.0, 1.0]), np.array([1.0])), '2 times but 1 amplitudes'),
    (lambda: Shaper('x', np.array([0.0, 1.0]), np.array([0.5, 0.6])), 'sum to 1.1'),
    (lambda: Shaper('x', np.array([0.1, 1.0]), np.array([0.5, 0.5])), 'start at 0 s'),
    (lambda: Shaper('x', np.array([0.0, np.inf]), np.array([0.5, 0.5])), 'finite'),
])
def test_bad_specs_are_rejected_with_a_reason(call, message):
    with pytest.raises(ShaperError) as err:
        call()
    assert message in str(err.value)
    assert '\n' not in str(err.value)


def _quintic_traj(distance=1.0, duration=0.6, n=61):
    t = np.linspace(0, duration, n)
    q, v, a = quintic(t, distance, duration)
    return Trajectory(('j1', 'j2'), t, np.column_stack([q, -0.5 * q]),
                      np.column_stack([v, -0.5 * v]), np.column_stack([a, -0.5 * a]))


def test_apply_is_the_convolution_and_keeps_the_samples_consistent():
    ref = _quintic_traj()
    s = zvd(F, 0.05)
    out = apply(s, ref, dt=1e-3)
    assert out.times[-1] == pytest.approx(0.6 + s.duration)
    np.testing.assert_allclose(out.positions[-1], [1.0, -0.5], atol=1e-12)
    np.testing.assert_allclose(out.velocities[[0, -1]], 0.0, atol=1e-9)
    k = 250
    tk = out.times[k]
    expect = sum(a * quintic(np.array([tk - ti]), 1.0, 0.6)[0][0]
                 for ti, a in zip(s.times, s.amplitudes))
    assert out.positions[k, 0] == pytest.approx(expect, abs=1e-9)
    np.testing.assert_allclose(np.gradient(out.positions[:, 0], out.times),
                               out.velocities[:, 0], atol=2e-3)
    np.testing.assert_allclose(np.gradient(out.velocities[:, 0], out.times),
                               out.accelerations[:, 0], atol=0.2)
    assert np.abs(out.velocities).max() <= np.abs(ref.velocities).max() + 1e-9


def test_a_shaped_move_leaves_no_residual_vibration_in_the_mode():
    """η̈ + 2ζω η̇ + ω² η = −q̈ (a mode driven by the joint acceleration): after the shaped
    move the mode is at rest, after the unshaped one it rings."""
    from scipy.signal import lsim

    zeta, w = 0.02, 2 * np.pi * F
    ref = _quintic_traj(duration=0.3, n=31)

    def ringing(traj):
        t = np.arange(0.0, traj.times[-1] + 2.0, 1e-4)
        acc = np.interp(t, traj.times, traj.accelerations[:, 0], right=0.0)
        A = np.array([[0, 1], [-w * w, -2 * zeta * w]])
        _, y, x = lsim((A, np.array([[0], [-1]]), np.eye(2), np.zeros((2, 1))), acc, t)
        after = t > traj.times[-1]
        return np.hypot(x[after, 0] * w, x[after, 1]).max()

    unshaped = ringing(apply(Shaper('none', np.array([0.0]), np.array([1.0])), ref, 1e-4))
    shaped = ringing(apply(zv(F, zeta), ref, 1e-4))
    assert unshaped > 0.1
    assert shaped < 0.01 * unshaped


def test_apply_rejects_a_move_that_does_not_end_at_rest_and_a_bad_dt():
    ref = _quintic_traj()
    moving = Trajectory(ref.joint_names, ref.times[:30], ref.positions[:30],
                        ref.velocities[:30], ref.accelerations[:30])
    with pytest.raises(ShaperError, match='rest-to-rest'):
        apply(zv(F), moving)
    with pytest.raises(ShaperError, match=r'dt 0 s outside \[1e-05, 1\] s'):
        apply(zv(F), ref, dt=0)
    with pytest.raises(ShaperError, match='strictly increasing'):
        apply(zv(F), Trajectory(('j',), np.array([0.0, 0.0]), np.zeros((2, 1))))
