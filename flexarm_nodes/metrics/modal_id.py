"""Natural frequency and damping ratio of each strain channel from free-decay segments.

Free decay of one lightly damped mode ([OptPZT] §4 / [DelayKF] identify modes this way):
    δ(t) = c + A e^{−σ t} cos(ω_d t + φ),   σ = ζ ω_n,   ω_d = ω_n √(1 − ζ²),
so  ω_n = √(ω_d² + σ²),  ζ = σ / ω_n.

Segments: the arm rests (every joint speed below `rest_speed` for at least `min_duration`;
without joint data the whole record) and the strain oscillation is well above the noise;
the decay is fitted from its largest early peak, or after the last sample at the channel's
saturation level when the amplifier clipped (≥ 3 samples at |δ| ≥ 0.999 max |δ|).
Per segment and channel: the dominant spectral peak (Hann window, zero padding, parabolic
interpolation) gives ω_d; a zero-phase band-pass around it isolates the mode; the Hilbert
envelope's log-linear fit gives σ (the log decrement per cycle is 2π σ/ω_d); a nonlinear
least-squares fit of the model above, started from these, refines (A, σ, ω_d, φ, c) on the
raw signal. Segments are grouped by the resting joint configuration (rounded to
`config_tolerance` rad), so an arm resting in several poses yields one result per pose.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.metrics.series import Series


@dataclass(frozen=True)
class ModeEstimate:
    """One identified mode: channel, pose, f_n [Hz], ζ, ω_n [rad/s], fit quality."""

    channel: str
    joint_positions: tuple[float, ...]
    frequency_hz: float
    damping_ratio: float
    damped_frequency_hz: float
    amplitude: float
    t_start: float
    duration: float
    fit_rms: float
    segments: int = 1

    @property
    def omega_n(self) -> float:
        return 2 * np.pi * self.frequency_hz


def rest_segments(t: np.ndarray, joint_speed: np.ndarray | None, rest_speed: float,
                  min_duration: float) -> list[tuple[int, int]]:
    """Index ranges [i0, i1) where max |joint speed| < rest_speed for ≥ min_duration."""
    if joint_speed is None or joint_speed.size == 0:
        return [(0, t.size)] if t.size and t[-1] - t[0] >= min_duration else []
    still = np.all(np.abs(joint_speed) < rest_speed, axis=1)
    out, i = [], 0
    while i < still.size:
        if not still[i]:
            i += 1
            continue
        j = i
        while j < still.size and still[j]:
            j += 1
        if t[j - 1] - t[i] >= min_duration:
            out.append((i, j))
        i = j
    return out


def _peak_hz(x: np.ndarray, dt: float, f_min: float) -> float:
    w = (x - x.mean()) * np.hanning(x.size)
    nfft = 16 * (1 << int(np.ceil(np.log2(max(2, x.size)))))
    mag = np.abs(np.fft.rfft(w, nfft))
    freqs = np.fft.rfftfreq(nfft, dt)
    lo = max(1, int(np.searchsorted(freqs, f_min)))
    k = lo + int(np.argmax(mag[lo:-1]))
    a, b, c = np.log(mag[k - 1:k + 2] + 1e-300)
    den = a - 2 * b + c
    return float((k + (0.5 * (a - c) / den if den else 0.0)) * freqs[1])


def fit_free_decay(t: np.ndarray, x: np.ndarray, f_min: float = 0.5
                   ) -> tuple[float, float, float, float, float] | None:
    """(f_n [Hz], ζ, f_d [Hz], amplitude, rms residual) of one decay record, or None.

    See the module docstring for the model and the steps.
    """
    from scipy.optimize import least_squares
    from scipy.signal import butter, hilbert, sosfiltfilt

    dt = float(np.median(np.diff(t)))
    if x.size < 32 or not np.isfinite(x).all():
        return None
    tt = t - t[0]
    fd = _peak_hz(x, dt, f_min)
    nyq = 0.5 / dt
    lo, hi = 0.6 * fd / nyq, min(1.4 * fd / nyq, 0.95)
    if not 0 < lo < hi < 1:
        return None
    y = sosfiltfilt(butter(2, [lo, hi], btype='band', output='sos'), x - x.mean())
    env = np.abs(hilbert(y))
    n_edge = min(x.size // 8, int(round(1.0 / (fd * dt))))
    sl = slice(n_edge, x.size - n_edge)
    good = env[sl] > 1e-12
    if good.sum() < 8:
        return None
    slope, icpt = np.polyfit(tt[sl][good], np.log(env[sl][good]), 1)
    sigma0 = max(-slope, 1e-6)
    amp0 = float(np.exp(icpt))
    wd0 = 2 * np.pi * fd
    c0 = float(x[-max(8, x.size // 10):].mean())
    phase0 = float(np.angle(hilbert(y)[n_edge])) - wd0 * tt[n_edge]

    def model(p):
        a, s, w, ph, c = p
        return c + a * np.exp(-s * tt) * np.cos(w * tt + ph)

    p0 = np.array([amp0, sigma0, wd0, phase0, c0])
    res = least_squares(lambda p: model(p) - x, p0, x_scale='jac', max_nfev=2000)
    a, s, w, _ph, _c = res.x
    if not (res.success and s > 0 and w > 0 and abs(w - wd0) < 0.2 * wd0):
        a, s, w = amp0, sigma0, wd0
    wn = float(np.hypot(w, s))
    rms = float(np.sqrt(np.mean((model(res.x) - x) ** 2)))
    return wn / (2 * np.pi), float(s / wn), float(w / (2 * np.pi)), float(abs(a)), rms


def identify_modes(strain: Series, joints: Series | None = None, *, rest_speed: float = 1e-3,
                   min_duration: float = 1.0, min_amplitude: float = 0.5,
                   config_tolerance: float = 0.05, f_min: float = 0.5) -> list[ModeEstimate]:
    """Identify (f_n, ζ) per strain channel and resting pose (see module docstring).

    strain: µε channels; joints: joint positions (values) and speeds are taken from
    `joints` (columns ``<name>.position`` / ``<name>.velocity``); min_amplitude [µε]: a
    segment whose oscillation is smaller is ignored.
    """
    speed = pos = None
    if joints is not None and len(joints):
        vcols = [i for i, n in enumerate(joints.names) if n.endswith('.velocity')]
        pcols = [i for i, n in enumerate(joints.names) if n.endswith('.position')]
        speed = np.column_stack([np.interp(strain.t, joints.t, joints.values[:, i])
                                 for i in vcols]) if vcols else None
        pos = np.column_stack([np.interp(strain.t, joints.t, joints.values[:, i])
                               for i in pcols]) if pcols else None
    found: dict[tuple, list[ModeEstimate]] = {}
    for i0, i1 in rest_segments(strain.t, speed, rest_speed, min_duration):
        q = tuple(float(v) for v in pos[i0:i1].mean(axis=0)) if pos is not None else ()
        key_q = tuple(round(v / config_tolerance) for v in q)
        for c, name in enumerate(strain.names):
            x = strain.values[i0:i1, c]
            k0 = int(np.argmax(np.abs(x - x.mean())[: max(1, x.size // 4)]))
            clipped = np.flatnonzero(np.abs(x) >= 0.999 * np.abs(x).max())
            if clipped.size >= 3 and clipped[-1] < x.size // 2:
                k0 = max(k0, int(clipped[-1]) + 1)  # amplifier saturation: fit after it
            x, tt = x[k0:], strain.t[i0 + k0:i1]
            if x.size < 32 or np.ptp(x) < 2 * min_amplitude:
                continue
            fit = fit_free_decay(tt, x, f_min)
            if fit is None:
                continue
            fn, zeta, fd, amp, rms = fit
            found.setdefault((name, key_q), []).append(ModeEstimate(
                name, q, fn, zeta, fd, amp, float(tt[0]), float(tt[-1] - tt[0]), rms))
    out = []
    for (_name, _k), items in found.items():
        w = np.array([m.duration for m in items])
        best = items[int(np.argmax(w))]
        out.append(ModeEstimate(
            best.channel, best.joint_positions,
            float(np.average([m.frequency_hz for m in items], weights=w)),
            float(np.average([m.damping_ratio for m in items], weights=w)),
            float(np.average([m.damped_frequency_hz for m in items], weights=w)),
            best.amplitude, best.t_start, float(w.sum()), best.fit_rms, len(items)))
    return out


def modes_yaml(modes: list[ModeEstimate], source: str) -> dict:
    """The identify output document (schema in docs/bags.md)."""
    return {'identified_modes': {
        'source': source,
        'method': 'free-decay damped-sinusoid least squares (Hilbert/log-decrement start)',
        'modes': [{
            'channel': m.channel,
            'joint_positions': [round(v, 6) for v in m.joint_positions],
            'frequency_hz': round(m.frequency_hz, 6),
            'natural_frequency_rad_s': round(m.omega_n, 6),
            'damping_ratio': round(m.damping_ratio, 6),
            'damped_frequency_hz': round(m.damped_frequency_hz, 6),
            'initial_amplitude': round(m.amplitude, 6),
            'fit_rms': round(m.fit_rms, 6),
            't_start_s': round(m.t_start, 6),
            'duration_s': round(m.duration, 6),
            'segments': m.segments,
        } for m in modes]}}
