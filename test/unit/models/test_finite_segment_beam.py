"""Finite-segment cantilever vs Euler–Bernoulli closed forms (frequencies, static deflection)."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.models import beam

from .finite_segment_robots import EI, LENGTH, RHO_A, THICK, cantilever_dict, plant_from

#: segments per link giving <= 2 % on mode 1 (with and without tip mass); docs/tudora.md
SEGMENTS_2PCT = 4


@pytest.mark.parametrize('tip_mass, tip_inertia', [(0.0, 0.0), (0.3, 0.0), (0.3, 1e-4)])
def test_first_mode_within_2pct_at_stated_segment_count(tip_mass, tip_inertia):
    ref = beam.natural_frequencies(2, LENGTH, EI, RHO_A, tip_mass, tip_inertia)
    f = plant_from(cantilever_dict(SEGMENTS_2PCT, tip_mass, tip_inertia)).natural_frequencies()
    err = abs(f[0] - ref[0]) / ref[0]
    print(f'n={SEGMENTS_2PCT} tip={tip_mass} kg: f1 {f[0]:.4f} Hz vs {ref[0]:.4f} Hz '
          f'({100 * err:.2f} %)')
    assert err <= 0.02


def test_mode_errors_shrink_with_segments():
    ref = beam.natural_frequencies(3, LENGTH, EI, RHO_A, 0.3, 0.0)
    errs = []
    for n in (2, 4, 8, 16):
        f = plant_from(cantilever_dict(n, 0.3)).natural_frequencies()[:2]
        errs.append(np.abs(f - ref[:2]) / ref[:2])
    errs = np.array(errs)
    assert np.all(np.diff(errs[:, 0]) < 0) and np.all(np.diff(errs[:, 1]) < 0)
    # second order: doubling n cuts the mode-1 error about four times
    assert errs[-2, 0] / errs[-1, 0] > 3.0
    assert errs[-1, 0] < 0.003 and errs[-1, 1] < 0.01


@pytest.mark.parametrize('segments', [SEGMENTS_2PCT, 8])
def test_static_tip_deflection_under_tip_load(segments):
    """Tip force ⟂ beam in its bending plane, integrated with step() to rest (ζ = 0.2)."""
    d = cantilever_dict(segments, 0.0, damping_ratio=0.2, bending_axis=(0.0, 1.0, 0.0))
    p = plant_from(d)
    p.reset()
    load = 0.5  # N, along +z (world); bending about y does not torque the z hub
    w = Wrench('beam', np.array([0.0, 0.0, load]), np.zeros(3))
    for _ in range(1500):
        p.step_n(0.0005, 4, np.zeros(1), None, [w])
    tip = p.arm_polylines()[0][-1]
    expected = beam.static_tip_deflection(load, LENGTH, EI)
    rfe = expected * (1 - 1 / (4 * segments ** 2))
    print(f'n={segments}: tip deflection {tip[2] * 1e3:.4f} mm vs PL³/3EI '
          f'{expected * 1e3:.4f} mm (RFE closed form {rfe * 1e3:.4f} mm)')
    assert abs(tip[2] - expected) / expected < 0.02
    assert abs(tip[2] - rfe) / rfe < 2e-3
    assert abs(p.joint_positions()[0]) < 1e-9
    # root strain from the first spring's moment: M(x1) = P (L − Δ/2), ε = M c / EI
    x1 = LENGTH / segments / 2
    assert p.strain()[0] == pytest.approx(-load * (LENGTH - x1) * THICK / 2 / EI * 1e6,
                                          rel=2e-3)


@pytest.mark.parametrize('position', [0.0, 0.1, 0.33])
def test_gauge_position_reads_the_bending_moment_there(position):
    """Near-massless beam with a 0.2 kg tip mass under gravity (static equilibrium from
    reset): M(s) = m g (L − s), ε(s) = M c / EI — exact for the interpolated spring moments
    since the moment is linear in x (s = 0 extrapolates to the root)."""
    d = cantilever_dict(SEGMENTS_2PCT, 0.2, bending_axis=(0.0, 1.0, 0.0))
    d['gravity'] = [0.0, 0.0, -9.81]
    d['joints'][0]['link']['elastic']['material']['density'] = 1.0
    d['sensors']['strain_gauges'][0]['position'] = position
    p = plant_from(d)
    p.reset()
    expected = 0.2 * 9.81 * (LENGTH - position) * THICK / 2 / EI * 1e6
    print(f's = {position} m: strain {p.strain()[0]:.4f} µε, m g (L − s) c / EI = '
          f'{expected:.4f} µε')
    assert abs(p.strain()[0]) == pytest.approx(expected, rel=2e-3)
