"""In-process closed loop on the shipped piezo_link: quintic move, L-type PZT vs off."""
import numpy as np
import pytest

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.cascade import LawSettings, LimitSettings, PiSettings
from flexarm_nodes.control.closed_loop import (
    RunSpec,
    decay_rate,
    rms_ratio,
    run_closed_loop,
    settling_time,
)
from flexarm_nodes.models.registry import build_plant


def quintic(T=0.5, qf=np.pi / 2):
    t = np.linspace(0, T, 26)
    s = t / T
    return Trajectory(('hub',), t, (qf * (10 * s**3 - 15 * s**4 + 6 * s**5))[:, None],
                      (qf * (30 * s**2 - 60 * s**3 + 30 * s**4) / T)[:, None],
                      (qf * (60 * s - 180 * s**2 + 120 * s**3) / T**2)[:, None])


def test_metrics_closed_forms():
    t = np.arange(0, 10, 0.001)
    x = np.exp(-0.5 * t) * np.cos(2 * np.pi * 3 * t)
    assert decay_rate(t, x, floor=0.01, window=0.5) == pytest.approx(0.5, rel=0.03)
    # |x| <= e^{-0.5 t} < 0.01 after ln(100)/0.5 = 9.21 s (last |cos| peak: within 1/6 s)
    assert 9.21 - 1 / 6 <= settling_time(t, x, 0.01) <= 9.21
    assert rms_ratio(0.1 * x, x) == pytest.approx(0.1)


def test_pzt_velocity_settles_the_quintic_residual_faster_than_off():
    plant = build_plant('piezo_link')
    spec = dict(duration=8.0, trajectory=quintic(), pi=PiSettings(bandwidth_hz=10.0),
                limits=LimitSettings(velocity_max=(10.0,), acceleration_max=(80.0,)))
    off = run_closed_loop(plant, RunSpec(**spec))
    pzt = run_closed_loop(plant, RunSpec(**spec, law=LawSettings(
        law='pzt_velocity', pzt_gains=(-0.02,), derivative_cutoff_hz=200.0)))
    assert off.q[-1, 0] == pytest.approx(np.pi / 2, abs=1e-3)
    s_off = settling_time(off.t, off.strain[:, 0], 1.0, 0.5)
    s_pzt = settling_time(pzt.t, pzt.strain[:, 0], 1.0, 0.5)
    assert s_pzt < 0.6 * s_off
    assert np.max(np.abs(pzt.pzt)) <= 150.0


def test_feedforward_study_separates_estimate_from_geometry():
    """[DelayKF]'s K_f on fem_link: one PZT cannot reach most of the hub torque's modal input,
    so even the true torque fed forward helps only a little; the estimated one lags."""
    from flexarm_studies.paper_runs import fem_feedforward_study

    s = fem_feedforward_study(duration=2.0, q0=1e10)
    assert 0.9 < s.residual < 1.0
    assert s.ratios[(True, True)] < s.ratios[(True, False)]          # true torque: helps
    assert s.ratios[(True, False)] == pytest.approx(s.ratios[(False, False)])  # unused
    assert s.ratios[(False, True)] > s.ratios[(True, True)]          # estimate: worse


def test_disturbance_oracle_without_excitation_is_refused():
    with pytest.raises(ValueError, match='needs an excitation'):
        run_closed_loop(build_plant('piezo_link'), RunSpec(duration=0.1,
                                                           disturbance_oracle=True))


def test_delay_effect_is_the_weighting_of_the_delay_free_state():
    """[DelayKF] on fem_link, true modal state: Q0·I on z = Φ^{-h} x(k+h) loses most of the
    damping at h = 3 (ΔT = 2 ms) or gains a lot (ΔT = 5 ms); the same weight on the
    predicted x(k+h) keeps the h = 0 figure at both, and with the estimate (2 ms) the
    delayed loop then does better than the undelayed one."""
    from flexarm_studies.paper_runs import fem_delay_weighting

    r = fem_delay_weighting(delays=(0, 3), duration=2.0, q0=1e10, hybrid=False).ratios
    assert r[('delay_free', True, 3)] > 2.5 * r[('delay_free', True, 0)]
    assert r[('predicted', True, 3)] == pytest.approx(r[('predicted', True, 0)], abs=0.01)
    assert r[('predicted', True, 0)] == pytest.approx(r[('delay_free', True, 0)])
    assert r[('predicted', False, 3)] < r[('predicted', False, 0)]
    r5 = fem_delay_weighting(delays=(0, 3), duration=2.0, q0=1e10, sensor_rate=200.0,
                              hybrid=False).ratios
    assert r5[('delay_free', True, 3)] < 0.75 * r5[('delay_free', True, 0)]
    assert r5[('predicted', True, 3)] == pytest.approx(r5[('predicted', True, 0)], abs=0.01)


def test_state_oracle_needs_the_estimated_law():
    with pytest.raises(ValueError, match='state_oracle'):
        run_closed_loop(build_plant('fem_link'), RunSpec(duration=0.1, state_oracle=True))


def test_a_planner_in_the_loop_is_given_the_measured_state_every_reference_period():
    plant = build_plant('piezo_link')
    calls = []

    def planner(t, q, v):
        calls.append((t, float(q[0]), float(v[0])))
        return np.array([0.5 if t < 0.5 else 0.0])      # 0.5 rad/s for 0.5 s, then stop

    r = run_closed_loop(plant, RunSpec(duration=1.5, q0=(0.0,), planner=planner,
                                       reference_period=0.05))
    assert [round(t, 3) for t, _, _ in calls[:3]] == [0.0, 0.05, 0.1]
    assert len(calls) == 31
    i = int(np.argmin(np.abs(r.t - calls[10][0])))     # what it was given is what was measured
    assert calls[10][1] == pytest.approx(r.q[i, 0]) and calls[10][2] == pytest.approx(r.v[i, 0])
    assert r.q[-1, 0] == pytest.approx(0.25, abs=0.02)   # ∫ μ dt through the velocity loop


def test_gravity_feedforward_holds_tudora3_from_the_first_cycle():
    plant = build_plant('tudora3')
    q0 = (0.0, -0.5, 0.5)
    held = run_closed_loop(plant, RunSpec(duration=0.3, q0=q0, gravity_feedforward=True))
    sag = run_closed_loop(plant, RunSpec(duration=0.3, q0=q0))
    drift = [float(np.max(np.abs(r.q - np.array(q0)))) for r in (held, sag)]
    assert drift[0] < 0.2 * drift[1]
