"""Planning requests (flexarm_nodes/offline/plan_request.py): the quintic against its closed
form, the shaped move's added time, the GA move, and impossible requests rejected before any
work with the shortest duration that would work."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_nodes.metrics.modal_id import ModeEstimate, modes_yaml
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.optimisers import GaSettings
from flexarm_nodes.offline.plan_request import (
    PlanRequest,
    PlanRequestError,
    minimum_duration,
    plan,
    quintic_peaks,
)
from flexarm_nodes.offline.shaper_modes import plant_modes, pose_pair_modes, shaper_for_modes
from flexarm_nodes.offline.trajectory_file import controller_limits


@pytest.fixture(scope='module')
def piezo():
    return build_plant('piezo_link')


@pytest.fixture(scope='module')
def tudora3():
    return build_plant('tudora3')


def test_quintic_is_the_closed_form(piezo):
    h, T = 1.2, 0.8
    p = plan(PlanRequest('quintic', 'piezo_link', (0.3,), (0.3 + h,), T, dt=0.01), piezo)
    t = p.trajectory.times
    assert t.size == 81 and t[-1] == T and p.method == 'quintic' and p.shaper is None
    s = t / T
    np.testing.assert_allclose(p.trajectory.positions[:, 0],
                               0.3 + h * (10 * s**3 - 15 * s**4 + 6 * s**5), atol=1e-15)
    np.testing.assert_allclose(p.trajectory.velocities[:, 0],
                               h * 30 * s**2 * (1 - s)**2 / T, atol=1e-13)
    np.testing.assert_allclose(p.trajectory.accelerations[:, 0],
                               h * 60 * s * (1 - s) * (1 - 2 * s) / T**2, atol=1e-12)
    v, a = quintic_peaks(h, T)       # 15h/(8T) at s = 1/2; 10h/(√3 T²) at s = 1/2 - √3/6
    assert np.max(p.trajectory.velocities) == pytest.approx(v[()], rel=1e-12)
    fine = plan(PlanRequest('quintic', 'piezo_link', (0.3,), (0.3 + h,), T, dt=1e-4), piezo)
    assert np.max(np.abs(fine.trajectory.accelerations)) == pytest.approx(a[()], rel=1e-6)


def test_minimum_duration_is_the_tighter_of_the_two_limits(piezo):
    L = controller_limits(piezo)          # 10.5 rad/s, 80 rad/s²
    # small move: the acceleration limit binds, T = sqrt(10 h / (sqrt(3) a))
    assert minimum_duration([0.0], [1.0], L) == pytest.approx(math.sqrt(10 / (math.sqrt(3)
                                                                             * 80)))
    # long move: the velocity limit binds, T = 15 h / (8 v)
    assert minimum_duration([-3.0], [3.0], L) == pytest.approx(15 * 6 / (8 * 10.5))
    # at the minimum the peaks are at the limits
    T = minimum_duration([0.0], [1.0], L)
    assert quintic_peaks(1.0, T)[1][()] == pytest.approx(80.0)


def test_a_too_short_duration_names_the_shortest_that_works(piezo):
    with pytest.raises(PlanRequestError) as err:
        plan(PlanRequest('quintic', 'piezo_link', (0.0,), (1.5708,), 0.2), piezo)
    text = str(err.value)
    assert text == ('--duration 0.2 s is too short: joint hub would reach acceleration 226.7 '
                    'rad/s² (limit 80 rad/s²); the shortest duration that works is 0.337 s')
    ok = plan(PlanRequest('quintic', 'piezo_link', (0.0,), (1.5708,), 0.337), piezo)
    assert ok.duration == 0.337
    with pytest.raises(PlanRequestError, match='would reach velocity 11.25 rad/s .limit '
                       r'10.5 rad/s.; the shortest duration that works is 1.072 s'):
        plan(PlanRequest('shaped', 'piezo_link', (-3.0,), (3.0,), 1.0), piezo)


@pytest.mark.parametrize('req,message', [
    (PlanRequest('quintic', 'piezo_link', (0.0, 0.0), (1.0,), 1.0),
     '--from: 2 values, expected 1 for piezo_link (hub) [rad]'),
    (PlanRequest('quintic', 'piezo_link', (0.0,), (3.2,), 1.0),
     '--to: hub = 3.2 rad outside its limits [-3, 3] rad'),
    (PlanRequest('quintic', 'piezo_link', (0.0,), (math.nan,), 1.0),
     '--to: hub = nan rad outside its limits [-3, 3] rad'),
    (PlanRequest('quintic', 'piezo_link', (0.0,), (1.0,), -1.0),
     '--duration -1 s: expected a value in (0, 600] s'),
    (PlanRequest('quintic', 'piezo_link', (0.0,), (1.0,), 1.0, dt=0.0),
     '--dt 0 s: expected a value in [0.0001, 1] s'),
    (PlanRequest('bang', 'piezo_link', (0.0,), (1.0,), 1.0),
     "method 'bang': expected one of quintic, ga, shaped"),
])
def test_malformed_requests(req, message, piezo):
    with pytest.raises(PlanRequestError) as err:
        plan(req, piezo)
    assert str(err.value) == message


def test_ga_is_for_piezo_link_only(tudora3):
    with pytest.raises(PlanRequestError, match="method ga: only for piezo_link .*not "
                       'tudora3; use quintic or shaped'):
        plan(PlanRequest('ga', 'tudora3', (0.0, 0.0, 0.0), (0.3, 0.3, 0.3), 4.0), tudora3)


def test_shaped_adds_exactly_the_shapers_duration(tudora3):
    q0, q1, T = (0.0, 0.0, 0.0), (0.5, 0.8, -0.5), 4.0
    p = plan(PlanRequest('shaped', 'tudora3', q0, q1, T, shaper='ZV'), tudora3)
    shaper = shaper_for_modes('ZV', pose_pair_modes(plant_modes(tudora3, q0),
                                                    plant_modes(tudora3, q1)))
    # the same shaper (the linearisation agrees to ~1e-12 between calls)
    assert p.duration == pytest.approx(T + shaper.duration, abs=1e-9)
    assert p.duration == T + p.shaper.added_time     # the file's header says so exactly
    assert p.shaper.added_time == pytest.approx(shaper.duration, abs=1e-9)
    assert p.shaper.kind == shaper.name == 'ZV*ZV*ZV'
    assert p.shaper.impulses == shaper.times.size
    np.testing.assert_allclose(p.trajectory.positions[-1], q1, atol=1e-12)
    np.testing.assert_allclose(p.trajectory.velocities[[0, -1]], 0.0, atol=1e-12)
    # positive impulses: never faster than the quintic
    v, _a = quintic_peaks(np.subtract(q1, q0), T)
    assert np.all(np.max(np.abs(p.trajectory.velocities), axis=0) <= v + 1e-12)


def test_shaped_from_identified_modes(piezo):
    est = [ModeEstimate('root_gauge', (0.0,), 4.0, 0.02, 4.0, 40.0, 0.5, 4.0, 0.05)]
    doc = modes_yaml(est, 'run.mcap')        # as `flexarm identify` writes it
    p = plan(PlanRequest('shaped', 'piezo_link', (0.0,), (1.0,), 0.5, shaper='ZV',
                         modes_doc=doc), piezo)
    f, z = p.shaper.modes[0]
    assert len(p.shaper.modes) == 1 and f == 4.0 and z == 0.02
    assert p.duration == pytest.approx(0.5 + 0.5 / (4.0 * math.sqrt(1 - 0.02**2)))


def test_ga_move_keeps_the_end_points_and_the_limits(piezo):
    p = plan(PlanRequest('ga', 'piezo_link', (0.0,), (1.5708,), 0.5,
                         ga=GaSettings(population=8, generations=2)), piezo)
    tr = p.trajectory
    assert p.method == 'ga' and tr.times[-1] == 0.5
    assert tr.positions[0, 0] == pytest.approx(0.0, abs=1e-12)
    assert tr.positions[-1, 0] == pytest.approx(1.5708, abs=1e-12)
    assert np.max(np.abs(tr.accelerations)) <= 80.0
