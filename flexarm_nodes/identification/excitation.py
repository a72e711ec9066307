"""Fourier-series excitation trajectories, optimised for the regressor's condition number.

Per joint j (the finite Fourier series of Swevers et al., the excitation [Liang2024] runs),
with ω_f = 2π / T and L harmonics:

    q_j(t)  = q0_j + Σ_l [ a_jl / (ω_f l) sin(ω_f l t) − b_jl / (ω_f l) cos(ω_f l t) ]
    q̇_j(t)  = Σ_l [ a_jl cos(ω_f l t) + b_jl sin(ω_f l t) ]
    q̈_j(t)  = Σ_l ω_f l [ −a_jl sin(ω_f l t) + b_jl cos(ω_f l t) ]

The trajectory is periodic; it starts and ends at rest at q_s (q̇ = q̈ = 0 at t = 0, hence
at every multiple of T) when Σ_l a_jl = 0, Σ_l l b_jl = 0 and q0_j = q_s,j + Σ_l b_jl /
(ω_f l). The last harmonic's a, b are fixed by the first two conditions; the free
coefficients x = (a_j1..a_j,L−1, b_j1..b_j,L−1) of every joint are chosen by SLSQP to

    min log cond(W_b(x))   s.t.  lo ≤ q ≤ hi,  |q̇| ≤ v_max,  |q̈| ≤ a_max  on a time grid

(W_b the base regressor stacked at `cond_samples` instants of one period; the limits are
linear in x, so they are exact linear constraints on the grid).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.optimize

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.regressor import BaseParameters, RigidRegressor
from flexarm_nodes.parameters import check_ranges, param


@dataclass(frozen=True)
class ExcitationSettings:
    """The excitation's shape and its optimisation (module docstring)."""

    period: float = field(default=6.0, metadata=param(
        'period T of the Fourier series', 's', low=1.0, high=120.0))
    harmonics: int = field(default=5, metadata=param(
        'number of harmonics L per joint', '', low=2, high=20))
    periods: int = field(default=2, metadata=param(
        'periods in the trajectory file', '', low=1, high=20))
    amplitude: float = field(default=1.0, metadata=param(
        'largest excursion from the start pose per joint', 'rad', low=0.05, high=3.2))
    cond_samples: int = field(default=100, metadata=param(
        'instants per period at which the condition number is evaluated', '', low=10,
        high=2000))
    grid: int = field(default=400, metadata=param(
        'instants per period at which the limits are enforced', '', low=50, high=20000))
    iterations: int = field(default=40, metadata=param(
        'SLSQP iterations (0: the feasible random start, not optimised)', '', low=0,
        high=1000))
    seed: int = field(default=0, metadata=param(
        'seed of the random start', '', low=0, high=2**31 - 1))

    def __post_init__(self) -> None:
        check_ranges(self, IdentificationError)   # the ranges declared above


@dataclass(frozen=True)
class FourierTrajectory:
    """A rest-to-rest Fourier trajectory (module docstring): coefficients a, b (n, L)
    [rad/s], offsets q0 (n,) [rad], period T [s]."""

    period: float
    a: np.ndarray
    b: np.ndarray
    q0: np.ndarray

    def evaluate(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, q̇, q̈) at times t (N,), each (N, n)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        L = self.a.shape[1]
        w = 2.0 * math.pi / self.period
        lw = w * np.arange(1, L + 1)
        s, c = np.sin(np.outer(t, lw)), np.cos(np.outer(t, lw))     # (N, L)
        q = self.q0[None, :] + s @ (self.a / lw).T - c @ (self.b / lw).T
        qd = c @ self.a.T + s @ self.b.T
        qdd = -s @ (self.a * lw).T + c @ (self.b * lw).T
        return q, qd, qdd


def _coefficients(x: np.ndarray, n: int, L: int) -> tuple[np.ndarray, np.ndarray]:
    X = x.reshape(n, 2, L - 1)
    a_free, b_free = X[:, 0], X[:, 1]
    ls = np.arange(1, L)
    a = np.hstack([a_free, -a_free.sum(axis=1, keepdims=True)])
    b = np.hstack([b_free, -(b_free * ls).sum(axis=1, keepdims=True) / L])
    return a, b


def trajectory_from(x: np.ndarray, start: np.ndarray, period: float, L: int
                    ) -> FourierTrajectory:
    """The trajectory of free coefficients x that starts at rest at `start`."""
    n = start.size
    a, b = _coefficients(np.asarray(x, dtype=float), n, L)
    lw = 2.0 * math.pi / period * np.arange(1, L + 1)
    return FourierTrajectory(period, a, b, start + (b / lw).sum(axis=1))


def _basis(t: np.ndarray, period: float, L: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per joint, q − q_s, q̇, q̈ as matrices (len t, 2(L−1)) times that joint's free x."""
    cols = []
    for i in range(2 * (L - 1)):
        x = np.zeros(2 * (L - 1))
        x[i] = 1.0
        tr = trajectory_from(x, np.zeros(1), period, L)
        cols.append([v[:, 0] for v in tr.evaluate(t)])
    return tuple(np.column_stack([c[k] for c in cols]) for k in range(3))


@dataclass(frozen=True)
class LimitBox:
    """Per joint position interval (n, 2) [rad], speed and acceleration bounds (n,)."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


def limit_box(start: np.ndarray, position_limits, velocity, acceleration,
              amplitude: float, margin: float = 0.05) -> LimitBox:
    """Robot limits shrunk by `margin` [rad], intersected with start ± amplitude.
    IdentificationError if the start is outside the shrunk limits."""
    lim = np.asarray(position_limits, dtype=float)
    lo, hi = lim[:, 0] + margin, lim[:, 1] - margin
    bad = np.flatnonzero((start < lo) | (start > hi))
    if bad.size:
        j = int(bad[0])
        raise IdentificationError(f'start[{j}] = {start[j]:g} rad: expected inside '
                                  f'[{lo[j]:g}, {hi[j]:g}] (joint limits less {margin:g} rad)')
    box = np.column_stack([np.maximum(lo, start - amplitude), np.minimum(hi, start + amplitude)])
    return LimitBox(box, np.asarray(velocity, dtype=float), np.asarray(acceleration, dtype=float))


@dataclass(frozen=True)
class ExcitationResult:
    """The trajectory, cond(W_b) of the random start and of the result, the solver's
    message and whether the result is inside the limits on the grid."""

    trajectory: FourierTrajectory
    start_condition: float
    condition: float
    message: str
    inside: bool


def design_excitation(reg: RigidRegressor, base: BaseParameters, start, box: LimitBox,
                      settings: ExcitationSettings = ExcitationSettings(),
                      progress=None) -> ExcitationResult:
    """An excitation per the module docstring. `progress(k, total)` is called after each
    SLSQP iteration. BLAS runs single-threaded inside: OpenBLAS's threads made the many
    small SVDs about 7× slower on a shared machine (docs/identification.md)."""
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1, user_api='blas'):
        return _design(reg, base, start, box, settings, progress)


def _design(reg, base, start, box, settings, progress) -> ExcitationResult:
    n, L, T = reg.n, settings.harmonics, settings.period
    start = np.asarray(start, dtype=float)
    tg = np.linspace(0.0, T, settings.grid, endpoint=False)
    Bq, Bv, Ba = _basis(tg, T, L)
    tc = np.linspace(0.0, T, settings.cond_samples, endpoint=False)
    m = 2 * (L - 1)

    # linear limits: per joint j, rows of Bq/Bv/Ba acting on x[j*m:(j+1)*m]
    rows, ub = [], []

    def block(B, j):
        M = np.zeros((B.shape[0], n * m))
        M[:, j * m:(j + 1) * m] = B
        return M

    for j in range(n):
        for B, hi, lo in ((Bq, box.position[j, 1] - start[j], start[j] - box.position[j, 0]),
                          (Bv, box.velocity[j], box.velocity[j]),
                          (Ba, box.acceleration[j], box.acceleration[j])):
            rows += [block(B, j), -block(B, j)]
            ub += [np.full(B.shape[0], hi), np.full(B.shape[0], lo)]
    A, u = np.vstack(rows), np.concatenate(ub)

    def cond(x) -> float:
        q, qd, qdd = trajectory_from(x, start, T, L).evaluate(tc)
        s = np.linalg.svd(base.regressor(reg.stack(q, qd, qdd)), compute_uv=False)
        return float(s[0] / s[-1]) if s[-1] > 0 else 1e300

    rng = np.random.default_rng(settings.seed)
    # higher harmonics weighted up: speed without much excursion, so that every friction
    # regime is visited from the start
    x0 = (rng.normal(size=(n, 2, L - 1)) * np.arange(1, L)).ravel()
    per = (A * x0[None, :]).reshape(A.shape[0], n, m).sum(axis=2)   # row share per joint
    for j in range(n):   # each joint scaled to 95 % of its own tightest limit
        worst = max(float(np.max(per[:, j] / u)), 1e-12)
        x0[j * m:(j + 1) * m] *= 0.95 / worst
    c0 = cond(x0)
    if settings.iterations == 0:
        return ExcitationResult(trajectory_from(x0, start, T, L), c0, c0, 'not optimised',
                                True)
    count = [0]

    def callback(_x) -> None:
        count[0] += 1
        if progress is not None:
            progress(count[0], settings.iterations)

    res = scipy.optimize.minimize(
        lambda x: math.log(cond(x)), x0, method='SLSQP',
        constraints=[{'type': 'ineq', 'fun': lambda x: u - A @ x, 'jac': lambda _x: -A}],
        options={'maxiter': settings.iterations, 'ftol': 1e-6}, callback=callback)
    x = res.x if np.all(A @ res.x <= u * (1 + 1e-6) + 1e-9) else x0
    return ExcitationResult(trajectory_from(x, start, T, L), c0, cond(x), str(res.message),
                            bool(np.all(A @ x <= u * (1 + 1e-6) + 1e-9)))


def sample(traj: FourierTrajectory, periods: int, rate: float) -> tuple[np.ndarray, ...]:
    """(t, q, q̇, q̈) over `periods` periods at `rate` [Hz], both ends included."""
    count = int(round(traj.period * periods * rate))
    t = np.linspace(0.0, traj.period * periods, count + 1)
    q, qd, qdd = traj.evaluate(t)
    qd[[0, -1]] = 0.0
    qdd[[0, -1]] = 0.0
    return (t, q, qd, qdd)
