"""The quintic + knot-deviation move: boundary conditions, interpolation, linearity."""
import math

import numpy as np
import pytest

from flexarm_nodes.offline.knot_move import KnotBasis, KnotMove, MoveSpecError


def test_zero_deviation_is_the_rest_to_rest_quintic():
    move = KnotMove(q_start=0.2, q_goal=1.0, duration=0.5, n_knots=4)
    t = np.linspace(0.0, 0.7, 141)
    q, v, a = KnotBasis(move, t).evaluate(np.zeros((1, 4)))
    s = np.clip(t / 0.5, 0, 1)
    np.testing.assert_allclose(q[0], 0.2 + 0.8 * (10 * s**3 - 15 * s**4 + 6 * s**5),
                               atol=1e-12)
    assert q[0, -1] == pytest.approx(1.0) and v[0, -1] == 0.0 and a[0, -1] == 0.0


def test_deviations_pass_through_the_knots_and_keep_the_boundary_conditions():
    move = KnotMove(n_knots=6)
    D = np.random.default_rng(1).uniform(-0.1, 0.1, (3, 6))
    plain = KnotBasis(move, move.knot_times).evaluate(np.zeros((1, 6)))[0]
    q = KnotBasis(move, move.knot_times).evaluate(D)[0]
    np.testing.assert_allclose(q - plain, D, atol=1e-12)
    ends = np.array([0.0, move.duration])
    q, v, a = KnotBasis(move, ends).evaluate(D)
    np.testing.assert_allclose(q, np.tile([0.0, math.pi / 2], (3, 1)), atol=1e-12)
    np.testing.assert_allclose(v, 0.0, atol=1e-9)
    np.testing.assert_allclose(a, 0.0, atol=1e-7)


def test_velocity_and_acceleration_are_the_derivatives_of_the_position():
    move = KnotMove(n_knots=5)
    t = np.linspace(0.0, move.duration, 20001)
    d = np.array([[0.05, -0.02, 0.03, 0.0, -0.04]])
    q, v, a = KnotBasis(move, t).evaluate(d)
    dt = t[1] - t[0]
    np.testing.assert_allclose(np.gradient(q[0], dt)[1:-1], v[0, 1:-1], atol=1e-4)
    np.testing.assert_allclose(np.gradient(v[0], dt)[1:-1], a[0, 1:-1], atol=1e-2)


def test_trajectory_value_spans_the_move():
    move = KnotMove(n_knots=3)
    traj = KnotBasis(move, np.zeros(1)).trajectory(np.array([0.01, 0.0, -0.01]), 'hub', 11)
    assert traj.joint_names == ('hub',) and traj.times[-1] == move.duration
    assert traj.positions[-1, 0] == pytest.approx(move.q_goal)
    assert traj.velocities[0, 0] == 0.0 == traj.velocities[-1, 0]


@pytest.mark.parametrize('bad, match', [
    (dict(n_knots=0), 'n_knots'), (dict(n_knots=2.5), 'n_knots'),
    (dict(duration=0.0), 'duration'), (dict(duration=float('inf')), 'duration'),
    (dict(q_goal=float('nan')), 'q_goal')])
def test_bad_moves_are_rejected(bad, match):
    with pytest.raises(MoveSpecError, match=match):
        KnotMove(**bad)


def test_wrong_number_of_deviations_is_rejected():
    with pytest.raises(MoveSpecError, match='expected 10'):
        KnotBasis(KnotMove(), np.zeros(3)).evaluate(np.zeros((2, 4)))
