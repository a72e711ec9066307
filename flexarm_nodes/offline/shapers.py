"""Input shapers: impulse trains that cancel a lightly damped mode (docs/offline.md).

A shaper is a train of impulses A_i at times t_i (t_0 = 0, Σ A_i = 1); a command convolved
with it reaches the same final value t_n = t_{last} later. The residual vibration of a mode
(ω, ζ) excited by the train, relative to a single unit impulse (Singer & Seering 1990), is

    V(ω, ζ) = e^{−ζ ω t_n} √( (Σ A_i e^{ζ ω t_i} cos ω_d t_i)² + (Σ A_i e^{ζ ω t_i} sin ω_d t_i)² ),
    ω_d = ω √(1 − ζ²),

reported here in percent. With T_d = 2π/ω_d and K = e^{−ζπ/√(1−ζ²)} at the design mode:

- ZV:  A = [1, K] / (1 + K),            t = [0, T_d/2]
- ZVD: A = [1, 2K, K²] / (1 + K)²,      t = [0, T_d/2, T_d]
- EI (extra-insensitive, Singhose, Seering & Singer 1994): three impulses with V = V_tol and
  ∂V/∂ω = 0 at the design frequency and V = 0 at one frequency on either side. Undamped:
  A = [(1 + V_tol)/4, (1 − V_tol)/2, (1 + V_tol)/4], t = [0, T/2, T].
- 2-hump EI (Singhose, Seering & Singer 1997): four impulses with V = 0 at the design
  frequency, two humps of height V_tol (∂V/∂ω = 0) around it and V = 0 at one frequency
  beyond each hump. Undamped: X = (V_tol² (√(1 − V_tol²) + 1))^{1/3},
  A_1 = A_4 = (3X² + 2X + 3V_tol²)/(16X), A_2 = A_3 = 1/2 − A_1, t = [0, T/2, T, 3T/2].

For ζ > 0 the EI constraints are solved numerically (scipy.optimize.root from the undamped
closed form with times scaled to T_d); the result agrees with the published curve fits
(the ones Klipper's EI and 2HUMP_EI use, V_tol = 5 %) to their fitting accuracy.

Several modes: :func:`convolve` (the impulse train of one shaper applied to the other's;
each mode keeps its own cancellation, durations add). :func:`apply` convolves a joint
trajectory with a shaper; with positive amplitudes the shaped velocity and acceleration stay
within the reference's extremes (a convex combination of shifted copies).
"""
from __future__ import annotations

import functools
import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import BPoly

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.offline.errors import ShaperError

#: Accepted damping ratios per constructor (EI families: where the constraint solve is tested).
MAX_DAMPING = {'ZV': 0.99, 'ZVD': 0.99, 'EI': 0.4, '2HUMP_EI': 0.2}
#: Accepted vibration tolerance of the EI families (fraction of unshaped).
VTOL_RANGE = (0.01, 0.1)
SUM_TOLERANCE = 1e-9


@dataclass(frozen=True, eq=False)
class Shaper:
    """An impulse train: times [s] (first 0, non-decreasing), amplitudes (sum 1).

    name: 'ZV', 'ZVD', 'EI', '2HUMP_EI' or a convolution 'ZV*ZVD'; modes: the (f [Hz], ζ)
    it was designed for.
    """

    name: str
    times: np.ndarray
    amplitudes: np.ndarray
    modes: tuple[tuple[float, float], ...] = field(default=())

    def __post_init__(self) -> None:
        t = np.asarray(self.times, dtype=float).reshape(-1)
        a = np.asarray(self.amplitudes, dtype=float).reshape(-1)
        if t.size == 0 or t.size != a.size:
            raise ShaperError(f'shaper {self.name}: {t.size} times but {a.size} amplitudes '
                              '(need the same number, at least 1)')
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(a))):
            raise ShaperError(f'shaper {self.name}: times and amplitudes must be finite')
        if t[0] != 0.0 or np.any(np.diff(t) < 0):
            raise ShaperError(f'shaper {self.name}: times must start at 0 s and not decrease '
                              f'(got {np.round(t, 6).tolist()})')
        if abs(a.sum() - 1.0) > 1e-6:
            raise ShaperError(f'shaper {self.name}: amplitudes sum to {a.sum():.6g}, must be 1')
        object.__setattr__(self, 'times', t)
        object.__setattr__(self, 'amplitudes', a)

    @property
    def duration(self) -> float:
        """Added move time [s]: the last impulse time."""
        return float(self.times[-1])


def _check_mode(kind: str, f: float, zeta: float) -> None:
    if not (isinstance(f, numbers.Real) and math.isfinite(f) and f > 0):
        raise ShaperError(f'{kind} shaper: frequency {f!r} Hz must be finite and > 0')
    hi = MAX_DAMPING[kind]
    if not (isinstance(zeta, numbers.Real) and math.isfinite(zeta) and 0 <= zeta <= hi):
        raise ShaperError(f'{kind} shaper: damping ratio {zeta!r} outside [0, {hi:g}]')


def _check_vtol(kind: str, vtol: float) -> None:
    lo, hi = VTOL_RANGE
    if not (isinstance(vtol, numbers.Real) and math.isfinite(vtol) and lo <= vtol <= hi):
        raise ShaperError(f'{kind} shaper: vtol {vtol!r} outside [{lo:g}, {hi:g}] '
                          '(fraction of the unshaped vibration)')


def _damped_period(f: float, zeta: float) -> tuple[float, float]:
    df = math.sqrt(1.0 - zeta * zeta)
    return 1.0 / (f * df), math.exp(-zeta * math.pi / df)


def zv(f: float, zeta: float = 0.0) -> Shaper:
    """Zero-vibration shaper: A = [1, K]/(1 + K), t = [0, T_d/2]."""
    _check_mode('ZV', f, zeta)
    td, k = _damped_period(f, zeta)
    return Shaper('ZV', np.array([0.0, 0.5 * td]), np.array([1.0, k]) / (1 + k),
                  ((float(f), float(zeta)),))


def zvd(f: float, zeta: float = 0.0) -> Shaper:
    """Zero-vibration-derivative shaper: A = [1, 2K, K²]/(1 + K)², t = [0, T_d/2, T_d]."""
    _check_mode('ZVD', f, zeta)
    td, k = _damped_period(f, zeta)
    return Shaper('ZVD', np.array([0.0, 0.5 * td, td]),
                  np.array([1.0, 2 * k, k * k]) / (1 + k) ** 2, ((float(f), float(zeta)),))


def _vector(times, amps, w: np.ndarray | float, zeta: float) -> np.ndarray:
    """(C, S) · e^{−ζωt_n} of the train at ω (rows: ω); |·| = V / 100."""
    w = np.atleast_1d(np.asarray(w, dtype=float))[:, None]
    wd = w * math.sqrt(1.0 - zeta * zeta)
    g = amps * np.exp(zeta * w * (times - times[-1]))
    return np.stack([(g * np.cos(wd * times)).sum(1), (g * np.sin(wd * times)).sum(1)], 1)


def residual(shaper: Shaper, f, zeta: float) -> np.ndarray | float:
    """Residual vibration [% of a unit impulse] of mode (f [Hz], ζ) under `shaper`.

    f may be an array (returns an array of the same shape) or a scalar (returns a float).
    """
    if not (math.isfinite(zeta) and 0 <= zeta < 1):
        raise ShaperError(f'residual: damping ratio {zeta!r} outside [0, 1)')
    fa = np.asarray(f, dtype=float)
    if not np.all(np.isfinite(fa)) or np.any(fa < 0):
        raise ShaperError('residual: frequencies must be finite and >= 0 Hz')
    v = 100.0 * np.linalg.norm(_vector(shaper.times, shaper.amplitudes,
                                       2 * np.pi * fa.reshape(-1), zeta), axis=1)
    return float(v[0]) if fa.ndim == 0 else v.reshape(fa.shape)


def _magnitude(times, amps, w, zeta):
    return float(np.linalg.norm(_vector(times, amps, w, zeta)))


def _slope(times, amps, w, zeta):
    h = 1e-5 * w
    return (_magnitude(times, amps, w + h, zeta) - _magnitude(times, amps, w - h, zeta)) / (
        2 * h) * w


def _extrema(times, amps, w0, zeta):
    """Local minima and maxima ratios r = ω/ω0 of |V| in (0.2, 1.8) (initial guesses)."""
    r = np.linspace(0.2, 1.8, 3201)
    m = np.linalg.norm(_vector(times, amps, r * w0, zeta), axis=1)
    inner = slice(1, -1)
    lo = r[inner][(m[inner] <= m[:-2]) & (m[inner] <= m[2:])]
    hi = r[inner][(m[inner] >= m[:-2]) & (m[inner] >= m[2:])]
    return lo, hi


def _solve(kind: str, f: float, zeta: float, amps0: np.ndarray, ratios0: np.ndarray,
           equations: Callable) -> Shaper:
    """Solve the EI-family constraints `equations(amps, times, ratios, w0, ζ)` for ζ > 0 by
    continuation in ζ (steps ≤ 0.02) from the undamped closed form (see module doc). V
    depends on ω t and ζ only: the solve is done at 1 Hz and the times scaled by 1/f."""
    amps, times = _solve_unit(kind, float(zeta), amps0.tobytes(), ratios0.tobytes(),
                              equations)
    return Shaper(kind, times / f, amps.copy(), ((float(f), float(zeta)),))


@functools.lru_cache(maxsize=256)
def _solve_unit(kind: str, zeta: float, amps0_bytes: bytes, ratios0_bytes: bytes,
                equations: Callable) -> tuple[np.ndarray, np.ndarray]:
    from scipy.optimize import root

    amps0, ratios0 = np.frombuffer(amps0_bytes), np.frombuffer(ratios0_bytes)
    n = amps0.size
    w0 = 2 * np.pi

    def unpack(x):
        amps = np.append(x[:n - 1], 1.0 - x[:n - 1].sum())
        return amps, np.concatenate([[0.0], x[n - 1:2 * n - 2]]), x[2 * n - 2:]

    x = np.concatenate([amps0[:-1], 0.5 * np.arange(1, n), ratios0])
    steps = int(math.ceil(zeta / 0.02))
    for z in np.linspace(0.0, zeta, steps + 1)[1:]:
        sol = root(lambda x, z=z: equations(*unpack(x), w0, z), x, method='hybr',
                   options={'xtol': 1e-12})
        a, t, r = unpack(sol.x)
        if np.max(np.abs(equations(a, t, r, w0, z))) > 1e-8 or np.any(a <= 0) or \
                np.any(np.diff(t) <= 0):
            raise ShaperError(f'{kind} shaper: no solution for zeta = {zeta:g} (the '
                              f'constraint solve failed at zeta = {z:.3g})')
        x = sol.x
    a, t, _r = unpack(x)
    return a, t


@functools.lru_cache(maxsize=64)
def _ei_equations(vtol):
    def equations(a, t, r, w0, z):
        return np.concatenate([
            [_magnitude(t, a, w0, z) - vtol, _slope(t, a, w0, z)],
            _vector(t, a, r * w0, z).reshape(-1)])
    return equations


@functools.lru_cache(maxsize=64)
def _two_hump_equations(vtol):
    def equations(a, t, r, w0, z):
        h1, h2, z1, z2 = r * w0
        return np.concatenate([
            _vector(t, a, w0, z).reshape(-1),
            [_magnitude(t, a, h1, z) - vtol, _slope(t, a, h1, z),
             _magnitude(t, a, h2, z) - vtol, _slope(t, a, h2, z)],
            _vector(t, a, np.array([z1, z2]), z).reshape(-1)])
    return equations


def ei(f: float, zeta: float = 0.0, vtol: float = 0.05) -> Shaper:
    """Extra-insensitive shaper: V = vtol (fraction) at f with a flat top, zeros either side."""
    _check_mode('EI', f, zeta)
    _check_vtol('EI', vtol)
    a0 = np.array([(1 + vtol) / 4, (1 - vtol) / 2, (1 + vtol) / 4])
    if zeta == 0.0:
        return Shaper('EI', np.array([0.0, 0.5, 1.0]) / f, a0, ((float(f), 0.0),))
    r_lo = math.acos(-(1 - vtol) / (1 + vtol)) / math.pi   # undamped zeros: r_lo, 2 − r_lo
    return _solve('EI', f, zeta, a0, np.array([r_lo, 2 - r_lo]), _ei_equations(vtol))


def two_hump_ei(f: float, zeta: float = 0.0, vtol: float = 0.05) -> Shaper:
    """Two-hump extra-insensitive shaper: V = 0 at f, humps of height vtol around it."""
    _check_mode('2HUMP_EI', f, zeta)
    _check_vtol('2HUMP_EI', vtol)
    x = (vtol * vtol * (math.sqrt(1 - vtol * vtol) + 1)) ** (1 / 3)
    a1 = (3 * x * x + 2 * x + 3 * vtol * vtol) / (16 * x)
    a0 = np.array([a1, 0.5 - a1, 0.5 - a1, a1])
    t0 = np.array([0.0, 0.5, 1.0, 1.5]) / f
    if zeta == 0.0:
        return Shaper('2HUMP_EI', t0, a0, ((float(f), 0.0),))
    zeros, humps = _extrema(t0, a0, 2 * np.pi * f, 0.0)
    side = zeros[np.abs(zeros - 1) > 0.05]
    guess = np.array([humps[humps < 1].max(), humps[humps > 1].min(),
                      side[side < 1].max(), side[side > 1].min()])
    return _solve('2HUMP_EI', f, zeta, a0, guess, _two_hump_equations(vtol))


#: Constructors by name (the order of `flexarm calibrate-shaper`'s table: short to long).
SHAPERS: dict[str, Callable[..., Shaper]] = {
    'ZV': zv, 'ZVD': zvd, 'EI': ei, '2HUMP_EI': two_hump_ei}


def design(kind: str, f: float, zeta: float = 0.0, vtol: float = 0.05) -> Shaper:
    """The shaper `kind` (a key of :data:`SHAPERS`, case-insensitive) for mode (f, ζ)."""
    key = str(kind).upper()
    if key not in SHAPERS:
        raise ShaperError(f'unknown shaper {kind!r}; expected one of ' + ', '.join(SHAPERS))
    return SHAPERS[key](f, zeta) if key in ('ZV', 'ZVD') else SHAPERS[key](f, zeta, vtol)


def convolve(a: Shaper, b: Shaper) -> Shaper:
    """The train of `a` convolved with `b`: impulses A_i B_j at t_i + t_j (coincident times
    merged). Cancels both shapers' modes; the duration is the sum."""
    t = (a.times[:, None] + b.times[None, :]).reshape(-1)
    amp = (a.amplitudes[:, None] * b.amplitudes[None, :]).reshape(-1)
    order = np.argsort(t, kind='stable')
    t, amp = t[order], amp[order]
    keep = np.concatenate([[True], np.diff(t) > 1e-12 * max(1.0, t[-1])])
    groups = np.cumsum(keep) - 1
    merged = np.bincount(groups, weights=amp)
    return Shaper(f'{a.name}*{b.name}', t[keep], merged, a.modes + b.modes)


def _splines(traj: Trajectory) -> list[BPoly]:
    times = np.asarray(traj.times, dtype=float).reshape(-1)
    P = np.asarray(traj.positions, dtype=float)
    n = len(traj.joint_names)
    V = None if traj.velocities is None else np.asarray(traj.velocities, dtype=float)
    A = None if traj.accelerations is None else np.asarray(traj.accelerations, dtype=float)
    if times.size < 2 or np.any(np.diff(times) <= 0) or not np.all(np.isfinite(times)):
        raise ShaperError('trajectory: need at least 2 points with strictly increasing, '
                          'finite times')
    for what, arr in (('positions', P), ('velocities', V), ('accelerations', A)):
        if arr is None:
            continue
        if arr.shape != (times.size, n):
            raise ShaperError(f'trajectory {what}: expected {times.size} points x {n} joints,'
                              f' got shape {arr.shape}')
        if not np.all(np.isfinite(arr)):
            raise ShaperError(f'trajectory {what} must be finite')
    if V is not None and (np.any(np.abs(V[0]) > 1e-9) or np.any(np.abs(V[-1]) > 1e-9)):
        raise ShaperError('trajectory: shaping needs a rest-to-rest reference (first and last '
                          'velocities 0 rad/s)')
    t0 = times - times[0]
    out = []
    for j in range(n):
        cols = [P[:, j]] + ([V[:, j]] if V is not None else []) + (
            [A[:, j]] if A is not None and V is not None else [])
        out.append(BPoly.from_derivatives(t0, np.stack(cols, axis=1)))
    return out


def apply(shaper: Shaper, traj: Trajectory, dt: float = 0.002) -> Trajectory:
    """The reference `traj` convolved with `shaper`, sampled every `dt` [s]:

        q_s(t) = Σ A_i q(t − t_i),   q̇_s, q̈_s likewise,

    with q held at its first (last) point before (after) the reference, whose velocity and
    acceleration are 0 there. The reference is interpolated as the trajectory executor does
    (piecewise polynomial through positions and, where given, velocities and accelerations;
    it must be rest-to-rest when velocities are given). The result lasts the reference's
    duration + `shaper.duration`, always has velocities and accelerations, and times from 0.
    """
    if not (math.isfinite(dt) and 1e-5 <= dt <= 1.0):
        raise ShaperError(f'apply: dt {dt!r} s outside [1e-05, 1] s')
    splines = _splines(traj)
    T = float(np.asarray(traj.times, dtype=float)[-1] - np.asarray(traj.times)[0])
    total = T + shaper.duration
    ts = np.arange(0.0, total, dt)
    ts = np.append(ts[ts < total - 1e-9 * max(1.0, total)], total)
    n = len(splines)
    derivs = [(s, s.derivative(1), s.derivative(2)) for s in splines]
    out = [np.zeros((ts.size, n)) for _ in range(3)]
    for ti, ai in zip(shaper.times, shaper.amplitudes):
        tau = ts - ti
        inside = (tau >= 0) & (tau <= T)
        tc = np.clip(tau, 0.0, T)
        for j, d in enumerate(derivs):
            out[0][:, j] += ai * d[0](tc)
            for k in (1, 2):
                out[k][:, j] += ai * np.where(inside, d[k](tc), 0.0)
    return Trajectory(tuple(traj.joint_names), ts, out[0], out[1], out[2])
