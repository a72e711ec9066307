"""Natural frequencies measured by time integration (free decay), for `flexarm demo/robots`.

For clamped mode i of the linearisation at q (K_ee φ_i = ω_i² M_ee φ_i, joints clamped):
start the plant at rest at q with the elastic coordinates at a φ_i, hold the joints with a
stiff PD law evaluated every internal step (hold bandwidth f_h well above the mode, so the
joints act as clamps), integrate the free decay and take the dominant frequency of the gauge
that sees the mode best. The spectrum peak of a Hann-windowed, 16× zero-padded record with
parabolic interpolation of the log magnitude estimates the damped frequency
ω_d = ω √(1 − ζ²) (≈ ω for ζ ≈ 0.01–0.02).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.models.plant import Plant
from flexarm_nodes.models.robot_facts import elastic_rest


def dominant_frequency(signal: Sequence[float], dt: float, f_min: float = 0.0) -> float:
    """Frequency [Hz] of the largest spectral peak above f_min of a uniformly sampled signal."""
    x = np.asarray(signal, dtype=float)
    x = (x - x.mean()) * np.hanning(x.size)
    nfft = 16 * (1 << int(np.ceil(np.log2(max(2, x.size)))))
    mag = np.abs(np.fft.rfft(x, nfft))
    freqs = np.fft.rfftfreq(nfft, dt)
    lo = max(1, int(np.searchsorted(freqs, f_min)))
    k = lo + int(np.argmax(mag[lo:-1]))
    if k <= 0 or k >= mag.size - 1:
        return float(freqs[k])
    a, b, c = np.log(mag[k - 1:k + 2] + 1e-300)
    denom = a - 2 * b + c
    shift = 0.5 * (a - c) / denom if denom != 0 else 0.0
    return float((k + shift) * (freqs[1] - freqs[0]))


@dataclass(frozen=True)
class ModeMeasurement:
    """One clamped mode: linearised and free-decay frequency [Hz], the gauge used."""

    index: int
    linearized_hz: float
    measured_hz: float
    gauge: str


def measure_clamped_modes(plant: Plant, q: Sequence[float] | None = None, n_modes: int = 3,
                          dt: float = 1e-4, cycles: float = 16.0, min_duration: float = 2.0,
                          strain_amplitude: float = 50.0) -> list[ModeMeasurement]:
    """Free-decay frequencies of the first `n_modes` clamped modes (see module docstring).

    dt: integration step [s] (the PD hold bandwidth is 0.2/dt rad/s); cycles / min_duration
    set the record length; strain_amplitude: initial peak strain of the excited mode [µε].
    """
    q0 = np.zeros(plant.n_joints) if q is None else np.asarray(q, dtype=float)
    plant.reset(q0, None, static=True)
    lin = plant.linearize(q0)
    freqs, phi = lin.clamped_modes()
    Ce = np.asarray(lin.C_strain, dtype=float)[:, lin.elastic]
    J = np.clip(np.diag(lin.M)[:lin.n_joints], 1e-9, None)
    w_h = 0.2 / dt
    kp, kd = J * w_h ** 2, 2 * 0.7 * J * w_h
    out = []
    for i in range(min(n_modes, len(freqs))):
        seen = Ce @ phi[:, i] if Ce.size else np.zeros(0)
        if seen.size == 0 or not np.any(np.abs(seen) > 1e-12):
            out.append(ModeMeasurement(i + 1, float(freqs[i]), float('nan'), ''))
            continue
        g = int(np.argmax(np.abs(seen)))
        plant.reset(q0, None, static=True)
        eta0 = lin_elastic_rest(plant, lin)
        plant.set_elastic_state(eta0 + phi[:, i] * strain_amplitude / abs(seen[g]))
        duration = max(min_duration, cycles / max(freqs[i], 1e-3))
        n = int(round(duration / dt))
        sample_every = max(1, int(round(1.0 / (20 * max(freqs[i], 1e-3)) / dt)))
        rec = []
        for k in range(n):
            dq = plant.joint_velocities()
            tau = -kp * (plant.joint_positions() - q0) - kd * dq
            plant.step(dt, tau)
            if k % sample_every == 0:
                rec.append(plant.strain()[g])
        f = dominant_frequency(rec, dt * sample_every, f_min=0.2 * freqs[i])
        out.append(ModeMeasurement(i + 1, float(freqs[i]), f, plant.gauge_names[g]))
    return out


def lin_elastic_rest(plant: Plant, lin) -> np.ndarray:
    """The plant's elastic coordinates at rest (static equilibrium), if it exposes them."""
    return elastic_rest(plant, lin.n - lin.n_joints)
