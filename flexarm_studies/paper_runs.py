"""The papers' closed-loop studies as in-process batch runs (no ROS), with the figures
the papers report beside them. Used by `flexarm cascade` and the docs.

- [OptPZT] (piezo_link): quintic 0 → π/2 rad in 0.5 s; settling time of the root strain to
  1 µε (the paper's 0.1 V through a 0.1 V/µε amplifier) with `off` and `pzt_velocity`.
- [DelayKF] (fem_link): torque-driven hub under a two-tone torque at the first two free
  resonances (unknown to the estimator); RMS ratio of the tip acceleration with
  `lqr_hybrid` vs `off`, over input delays h, with and without the feed-forward; the same
  with the LQR weight on the predicted state x̂_{k+h} instead of z (`lqr_cost`), each also
  with the true modal state given to the law.
- [EAMPC] (tudora3): link-1 free-decay rate with `strain_feedback` at q2 = 0, −π/4, −π/2.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.cascade import LawSettings, LimitSettings, PiSettings, build_law
from flexarm_nodes.control.closed_loop import (
    RunSpec,
    decay_rate,
    rms_ratio,
    run_closed_loop,
    settling_time,
)
from flexarm_nodes.control.lqr import feedforward_residual
from flexarm_nodes.estimation.estimator import EstimatorSettings
from flexarm_nodes.models.registry import build_plant

OPTPZT_FIGURES = {'quintic': 9.5, 'optimal': 4.3, 'optimal+pzt': 2.3}
DELAYKF_FIGURES = {'delay_0': 0.10, 'delay_3': 0.04, 'hybrid': 0.038}


def quintic(joint: str, qf: float = np.pi / 2, T: float = 0.5, n: int = 26) -> Trajectory:
    """Rest-to-rest quintic 0 → qf in T (positions, velocities, accelerations)."""
    t = np.linspace(0.0, T, n)
    s = t / T
    return Trajectory((joint,), t, (qf * (10 * s**3 - 15 * s**4 + 6 * s**5))[:, None],
                      (qf * (30 * s**2 - 60 * s**3 + 30 * s**4) / T)[:, None],
                      (qf * (60 * s - 180 * s**2 + 120 * s**3) / T**2)[:, None])


@dataclass(frozen=True)
class PiezoStudy:
    bandwidth_hz: float
    pzt_gain: float
    settle_off: float
    settle_pzt: float
    residual_off: float      # peak |strain| 1 s after the stop [µε]
    residual_pzt: float
    peak_voltage: float


def piezo_settling(duration: float = 12.0, bandwidth_hz: float = 10.0,
                   pzt_gain: float = -0.02, cutoff_hz: float = 200.0) -> PiezoStudy:
    plant = build_plant('piezo_link')
    base = dict(duration=duration, trajectory=quintic(plant.joint_names[0]),
                pi=PiSettings(bandwidth_hz=bandwidth_hz),
                limits=LimitSettings(velocity_max=(10.0,), acceleration_max=(80.0,)))
    off = run_closed_loop(plant, RunSpec(**base))
    pzt = run_closed_loop(plant, RunSpec(**base, law=LawSettings(
        law='pzt_velocity', pzt_gains=(pzt_gain,), derivative_cutoff_hz=cutoff_hz)))

    def resid(r):
        m = (r.t >= 1.5) & (r.t < 1.8)
        return float(np.max(np.abs(r.strain[m, 0])))
    return PiezoStudy(bandwidth_hz, pzt_gain, settling_time(off.t, off.strain[:, 0], 1.0, 0.5),
                      settling_time(pzt.t, pzt.strain[:, 0], 1.0, 0.5), resid(off), resid(pzt),
                      float(np.max(np.abs(pzt.pzt))))


def fem_estimator_settings() -> EstimatorSettings:
    """Six flexible modes (the gauge next to the PZT needs more than three), torque unknown."""
    return EstimatorSettings(n_modes=6, torque_input='unknown', strain_noise_std=0.05,
                             accel_noise_std=0.02, disturbance_rate_std=0.5)


def fem_excitation(plant, amplitude: float = 0.01):
    """Two-tone hub torque at the first two free resonances ([DelayKF] §5.4)."""
    from flexarm_nodes.estimation.modal import modal_model

    f = modal_model(plant.linearize()).freqs_hz[:2]

    def exc(t: float) -> np.ndarray:
        return np.array([amplitude * (np.sin(2 * np.pi * f[0] * t) +
                                      np.sin(2 * np.pi * f[1] * t))])
    return exc, f


@dataclass(frozen=True)
class FemStudy:
    frequencies: tuple[float, float]
    q0: float
    r: float
    ratios: dict[tuple[int, bool], float]     # (h, feed-forward) -> RMS ratio
    peak_voltage: dict[tuple[int, bool], float]


def fem_rms_ratios(delays=(0, 1, 2, 3, 4, 6), duration: float = 4.0, q0: float = 1e8,
                   r: float = 1.0, settle: float = 0.5) -> FemStudy:
    plant = build_plant('fem_link')
    exc, f = fem_excitation(plant)
    est = fem_estimator_settings()
    base = dict(duration=duration, excitation=exc, pi_enabled=False)
    off = run_closed_loop(plant, RunSpec(**base))
    m = off.t >= settle
    ratios, vmax = {}, {}
    for h in delays:
        for ff in (False, True):
            res = run_closed_loop(plant, RunSpec(**base, law=LawSettings(
                law='lqr_hybrid', lqr_q0=q0, lqr_r=r, lqr_delay_steps=h, feedforward=ff,
                estimator=est)))
            ratios[(h, ff)] = rms_ratio(res.accel[m, 1], off.accel[m, 1])
            vmax[(h, ff)] = float(np.max(np.abs(res.pzt)))
    return FemStudy((float(f[0]), float(f[1])), q0, r, ratios, vmax)


@dataclass(frozen=True)
class FeedforwardStudy:
    residual: float                               # ‖Γ_f − Γ̄ K_f‖ / ‖Γ_f‖
    ratios: dict[tuple[bool, bool], float]        # (true disturbance?, feed-forward) -> RMS


def fem_feedforward_study(duration: float = 4.0, q0: float = 1e8, r: float = 1.0,
                          settle: float = 0.5) -> FeedforwardStudy:
    """Why K_f = Γ̄⁺Γ_f does little here: the residual share of the hub torque's modal input
    that the one PZT cannot reach, and the RMS ratios (h = 0) with the estimated and with
    the true torque given to the law, each with and without the feed-forward."""
    plant = build_plant('fem_link')
    exc, _ = fem_excitation(plant)
    est = fem_estimator_settings()
    law = build_law(LawSettings(law='lqr_hybrid', lqr_q0=q0, lqr_r=r, estimator=est),
                    plant.linearize(), len(plant.gauge_names))
    residual = feedforward_residual(law.delay.Gamma_bar, law.dm.Gamma_f)
    base = dict(duration=duration, excitation=exc, pi_enabled=False)
    off = run_closed_loop(plant, RunSpec(**base))
    m = off.t >= settle
    ratios = {}
    for oracle in (False, True):
        for ff in (False, True):
            res = run_closed_loop(plant, RunSpec(**base, disturbance_oracle=oracle, law=LawSettings(
                law='lqr_hybrid', lqr_q0=q0, lqr_r=r, feedforward=ff, estimator=est)))
            ratios[(oracle, ff)] = rms_ratio(res.accel[m, 1], off.accel[m, 1])
    return FeedforwardStudy(residual, ratios)


@dataclass(frozen=True)
class DelayWeightingStudy:
    sample_time: float                            # ΔT [s]
    delays: tuple[int, ...]
    ratios: dict[tuple[str, bool, int], float]    # (lqr_cost, true state?, h) -> RMS, no K_f
    hybrid: dict[int, float]                      # lqr_cost predicted, estimate, with K_f


def fem_delay_weighting(delays=(0, 1, 2, 3, 4, 6), duration: float = 4.0, q0: float = 1e8,
                        r: float = 1.0, settle: float = 0.5, sensor_rate: float = 500.0,
                        hybrid: bool = True) -> DelayWeightingStudy:
    """Where the delay dependence of `fem_rms_ratios` comes from: the RMS ratio over h with
    Q0·I on z = Φ^{−h} x̂_{k+h} (lqr_cost delay_free, [DelayKF] eq. 35 on the transform of
    §2.4) and on x̂_{k+h} itself (predicted), each with the estimate and with the true modal
    state (RunSpec.state_oracle), at the sample time 1/sensor_rate; `hybrid`: also the
    predicted cost with K_f (else `.hybrid` is empty)."""
    from dataclasses import replace

    plant = build_plant('fem_link')
    exc, _ = fem_excitation(plant)
    est = replace(fem_estimator_settings(), dt=1.0 / sensor_rate)
    base = dict(duration=duration, excitation=exc, pi_enabled=False, sensor_rate=sensor_rate)
    off = run_closed_loop(plant, RunSpec(**base))
    m = off.t >= settle

    def ratio(h: int, cost: str, oracle: bool, ff: bool) -> float:
        res = run_closed_loop(plant, RunSpec(**base, state_oracle=oracle, law=LawSettings(
            law='lqr_hybrid', lqr_q0=q0, lqr_r=r, lqr_delay_steps=h, lqr_cost=cost,
            feedforward=ff, estimator=est)))
        return rms_ratio(res.accel[m, 1], off.accel[m, 1])
    ratios, with_ff = {}, {}
    for h in delays:
        for cost in ('delay_free', 'predicted'):
            for oracle in (False, True):
                ratios[(cost, oracle, h)] = ratio(h, cost, oracle, False)
        if hybrid:
            with_ff[h] = ratio(h, 'predicted', False, True)
    return DelayWeightingStudy(1.0 / sensor_rate, tuple(delays), ratios, with_ff)


def tudora_initial_deflection(plant, q, amount: float = 0.002) -> np.ndarray:
    """Static equilibrium at q plus `amount` rad on every upper-arm (plane 1) segment."""
    el = np.asarray(plant.static_elastic(q), dtype=float).copy()
    idx = [i for i, n in enumerate(plant.elastic_names) if n.startswith('upper_arm')]
    el[idx] += amount
    return el


def tudora_decay(gains, q2_values=(0.0, -np.pi / 4, -np.pi / 2), duration: float = 4.0,
                 bandwidth_hz: float = 8.0) -> dict[float, tuple[float, float]]:
    """q2 -> (decay rate off, decay rate strain_feedback) of gauge 1 [1/s], arm straight."""
    plant = build_plant('tudora3')
    out = {}
    for q2 in q2_values:
        q = (0.0, float(q2), 0.0)
        el = tuple(tudora_initial_deflection(plant, q))
        spec = dict(duration=duration, q0=q, elastic0=el, reference=lambda t: np.zeros(3),
                    pi=PiSettings(bandwidth_hz=bandwidth_hz),
                    limits=LimitSettings(velocity_max=(2.0,), acceleration_max=(10.0,)))
        rates = []
        for law in ('off', 'strain_feedback'):
            res = run_closed_loop(plant, RunSpec(**spec, law=LawSettings(
                law=law, strain_gains=tuple(np.asarray(gains, float).reshape(-1)))))
            rates.append(decay_rate(res.t, res.strain[:, 0]))
        out[float(q2)] = (rates[0], rates[1])
    return out
