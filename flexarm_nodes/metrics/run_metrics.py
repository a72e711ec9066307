"""Metrics of one run (or two), from decoded streams; numpy in, numbers out.

- motion end t_e: last time the velocity reference (else a joint speed) exceeds `v_eps`.
- static offset δ̄: mean strain over the last 10 % of the record (gravity, gauge offset).
- settling time to a threshold ε ([OptPZT] §5 uses 0.1 V = 1 µε):
  T_s = (first t ≥ t_e after which |δ(t) − δ̄| < ε for good) − t_e; None if never.
- residual peak: max_{t ≥ t_e} |δ(t) − δ̄|; RMS after the motion: √mean((δ − δ̄)²), t ≥ t_e;
  RMS ratio between two runs: RMS_B / RMS_A per channel.
- controllability over time ([EAMPC] §2): f(t) = |cos q₂(t)| — the share of joint-1 torque
  that reaches vibration plane 1 of a yaw-pitch arm (1 for one-joint robots).
- the tip accelerometer (robots with one, e.g. ind6's flange IMU), per axis: the same
  settling time, residual peak and RMS after the motion of its specific force [m/s²]
  (offset: gravity and the bias), to `accel_threshold` [m/s²].
- solve-time statistics: every positive status value whose key contains 'solve' and 'time'
  (ms; 0 means no solve that tick).
- events: status entries at level WARN/ERROR, or mentioning reject/watchdog/timeout/stale.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field

import numpy as np

from flexarm_nodes.metrics.series import Series


def motion_end(t: np.ndarray, speeds: np.ndarray, v_eps: float = 1e-3) -> float:
    """Last time any column of `speeds` exceeds v_eps in magnitude (t[0] if never)."""
    if speeds.size == 0:
        return float(t[0]) if t.size else 0.0
    moving = np.any(np.abs(speeds.reshape(t.size, -1)) > v_eps, axis=1)
    idx = np.flatnonzero(moving)
    return float(t[idx[-1]]) if idx.size else float(t[0])


def static_offset(x: np.ndarray) -> float:
    return float(np.mean(x[-max(1, x.size // 10):]))


def settling_time(t: np.ndarray, x: np.ndarray, threshold: float, t_end: float,
                  offset: float | None = None) -> float | None:
    """T_s after t_end (see module docstring); None if |x − offset| ends above threshold."""
    off = static_offset(x) if offset is None else offset
    after = t >= t_end
    dev = np.abs(x[after] - off)
    tt = t[after]
    if dev.size == 0 or dev[-1] >= threshold:
        return None
    above = np.flatnonzero(dev >= threshold)
    if above.size == 0:
        return 0.0
    return float(tt[above[-1] + 1] - t_end)  # dev[-1] < threshold: the index exists


def residual_peak(t: np.ndarray, x: np.ndarray, t_end: float,
                  offset: float | None = None) -> float:
    off = static_offset(x) if offset is None else offset
    after = x[t >= t_end]
    return float(np.max(np.abs(after - off))) if after.size else 0.0


def rms_after(t: np.ndarray, x: np.ndarray, t_end: float, offset: float | None = None) -> float:
    off = static_offset(x) if offset is None else offset
    after = x[t >= t_end]
    return float(np.sqrt(np.mean((after - off) ** 2))) if after.size else 0.0


def controllability(joints: Series) -> tuple[np.ndarray, np.ndarray]:
    """(t, f(t)) with f = |cos q₂| (1 for single-joint arms)."""
    pos = [i for i, n in enumerate(joints.names) if n.endswith('.position')]
    if len(pos) < 2:
        return joints.t, np.ones_like(joints.t)
    return joints.t, np.abs(np.cos(joints.values[:, pos[1]]))


@dataclass
class ChannelMetrics:
    name: str
    settling_s: float | None
    residual_peak: float
    rms_after: float
    offset: float


@dataclass
class RunMetrics:
    motion_end_s: float  # from the first sample
    duration_s: float
    channels: list[ChannelMetrics] = field(default_factory=list)
    controllability_mean: float | None = None
    controllability_min: float | None = None
    solve_ms: dict[str, float] = field(default_factory=dict)
    events: list[str] = field(default_factory=list)


_SOLVE = re.compile(r'solve.*time|time.*solve', re.I)
_EVENT = re.compile(r'reject|watchdog|timeout|stale|miss', re.I)


def solve_time_stats(status: list[tuple[float, list]]) -> dict[str, float]:
    """n, median, p95, max [ms] over every solve-time status value."""
    vals = []
    for _t, entries in status:
        for e in entries:
            for k, v in e.values.items():
                if _SOLVE.search(k):
                    try:
                        x = float(v)
                    except ValueError:
                        continue
                    if x > 0:  # 0 = no solve this tick (idle planner)
                        vals.append(x * 1e3 if k.endswith('_s') else x)
    if not vals:
        return {}
    a = np.asarray(vals)
    return {'n': float(a.size), 'median_ms': float(np.median(a)),
            'p95_ms': float(np.percentile(a, 95)), 'max_ms': float(a.max())}


def status_events(status: list[tuple[float, list]], limit: int = 50) -> list[str]:
    """'t s: name: message' for WARN/ERROR entries or event-like messages (deduplicated)."""
    out, seen = [], set()
    for t, entries in status:
        for e in entries:
            if int(e.level) >= 1 or _EVENT.search(e.message):
                key = (e.name, e.message)
                if key in seen:
                    continue
                seen.add(key)
                out.append(f'{t:.3f} s: {e.name}: {e.message}')
    return out[:limit]


def run_metrics(strain: Series | None, joints: Series | None,
                reference: Series | None, status: list[tuple[float, list]],
                threshold: float = 1.0, accel: Series | None = None,
                accel_threshold: float = 0.1) -> RunMetrics:
    """All metrics of one run (module docstring); threshold in the strain unit (µε),
    accel_threshold in m/s² for the tip accelerometer's channels."""
    if reference is not None and len(reference):
        t_end = motion_end(reference.t, reference.values)
    elif joints is not None and len(joints):
        vel = [i for i, n in enumerate(joints.names) if n.endswith('.velocity')]
        t_end = motion_end(joints.t, joints.values[:, vel])
    else:
        t_end = float(strain.t[0]) if strain is not None and len(strain) else 0.0
    t_all = [s.t for s in (strain, joints) if s is not None and len(s)]
    t0 = float(min(t[0] for t in t_all)) if t_all else 0.0
    duration = float(max(t[-1] for t in t_all)) - t0 if t_all else 0.0
    m = RunMetrics(t_end - t0, duration)  # motion end relative to the record start
    for series, thr in ((strain, threshold), (accel, accel_threshold)):
        if series is None:
            continue
        for i, name in enumerate(series.names):
            x = series.values[:, i]
            off = static_offset(x)
            m.channels.append(ChannelMetrics(
                name, settling_time(series.t, x, thr, t_end, off),
                residual_peak(series.t, x, t_end, off), rms_after(series.t, x, t_end, off),
                off))
    if joints is not None and len(joints):
        _t, f = controllability(joints)
        m.controllability_mean, m.controllability_min = float(f.mean()), float(f.min())
    m.solve_ms = solve_time_stats(status)
    m.events = status_events(status)
    return m
