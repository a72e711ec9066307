"""The Cartesian line: its speed profile in closed form and FK(IK(x)) = x."""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.cartesian_line import (
    CartesianLineError,
    flange_pose,
    line_profile,
    plan_line,
    solve_ik,
)


def test_the_profile_covers_the_length_at_the_cruise_speed():
    prof = line_profile([0, 0, 0], [0.727, 0, 0], 0.2, 0.3)
    assert prof.duration == pytest.approx(0.727 / 0.2 + 0.3)
    t = np.linspace(0, prof.duration, 20001)
    s, v, a = prof.sample(t)
    assert s[-1] == pytest.approx(0.727, abs=1e-12)
    assert np.max(v) == pytest.approx(0.2)
    assert np.max(a) == pytest.approx(math.pi * 0.2 / (2 * 0.3), rel=1e-6)
    np.testing.assert_allclose(np.gradient(s, t), v, atol=1e-5)
    assert v[0] == a[0] == v[-1] == 0.0


def test_fk_of_ik_is_the_target():
    p = build_plant('ind6')
    start = flange_pose(p.model, 'flange_tip', p.spec.poses['p1'])
    target = pin.SE3(start.rotation, np.array([1.0, 0.05, 0.4]))
    q, err = solve_ik(p.model, 'flange_tip', target, p.spec.poses['p1'])
    M = flange_pose(p.model, 'flange_tip', q)
    assert err < 1e-10
    np.testing.assert_allclose(M.translation, target.translation, atol=1e-10)
    np.testing.assert_allclose(M.rotation, target.rotation, atol=1e-10)


def test_the_line_from_p1_ends_at_the_test_pose_and_stays_on_the_line():
    p = build_plant('ind6')
    line = plan_line(p.model, p.joint_names, 'flange_tip', p.spec.poses['p1'],
                     [1.317, 0.0, 0.294], 0.2, 0.3, 0.01)
    np.testing.assert_allclose(line.trajectory.positions[-1], p.spec.poses['test'], atol=1e-3)
    for k in (0, 100, len(line.path) - 1):
        pos = flange_pose(p.model, 'flange_tip', line.trajectory.positions[k]).translation
        np.testing.assert_allclose(pos, line.path[k], atol=1e-9)
    np.testing.assert_allclose(line.path[:, 1], 0.0, atol=1e-9)           # in the x-z plane
    np.testing.assert_allclose(line.path[:, 2], 0.294, atol=2e-4)         # p1 is P1 to 0.2 mm


def test_an_unreachable_point_and_bad_speeds_are_one_line():
    p = build_plant('ind6')
    with pytest.raises(CartesianLineError, match='out of reach'):
        plan_line(p.model, p.joint_names, 'flange_tip', p.spec.poses['p1'], [3.0, 0, 0.3],
                  0.2, 0.3, 0.01)
    with pytest.raises(CartesianLineError, match=r'--speed 0 mm/s: expected a value in'):
        line_profile([0, 0, 0], [1, 0, 0], 0.0, 0.3)
