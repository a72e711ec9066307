"""Physically consistent identification: least squares under the pseudo-inertia LMIs
([Liang2024] eqs. 6–12, as a semidefinite program solved by cvxpy with Clarabel).

    min_δ  ‖Γ − W_b K δ‖² / ‖Qᵀ Γ‖² + ε ‖P_N δ‖²
    s.t.   J_k(δ_k) ⪰ 0,  m_k ≥ m_min              (every link k; physical.pseudo_inertia)
           B_j ≥ 0,  F_c1, F_v1, F_c2, F_v2 ≥ 0     (rotors, eq. 3 friction, every joint j)

The variable is the full parameter vector δ, mapped to the base parameters by β = K δ
(regressor.BaseParameters): that is [Liang2024]'s split of the unknowns into the base
parameters β and the independent remainder δ_d, written with the one-to-one map folded in.
The squared error is taken through the thin QR of W_b (‖Γ − W_b β‖² = ‖Qᵀ Γ − R β‖² +
const), so the program's size does not grow with the number of samples; [Liang2024]
writes the same objective as a Schur-complement LMI (eq. 9), which a conic solver does for
us. P_N projects onto the null space of K, the directions the torques cannot see: ε
(default 1e-10) only picks one δ among the many with the same β and does not bias β.

`feasibility(β)` asks the converse question of an unconstrained β̂: the smallest t such
that some δ with K δ = β has J_k + t 1 ⪰ 0, B + t ≥ 0 and friction + t ≥ 0. t > 0 means no
physical robot has these base parameters; the completion found names what breaks.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.regressor import BaseParameters
from flexarm_nodes.parameters import param


@dataclass(frozen=True)
class ConsistentSettings:
    """Settings of the semidefinite program (module docstring)."""

    min_mass: float = field(default=1e-3, metadata=param(
        'lower bound on every link mass (masses > 0)', 'kg', low=0.0, high=1e3))
    regularisation: float = field(default=1e-10, metadata=param(
        'ε on the null-space part of δ: picks one full vector among those with the same '
        'base parameters', '', low=0.0, high=1e-2))
    solver: str = field(default='CLARABEL', metadata=param(
        'cvxpy solver', choices=('CLARABEL', 'SCS')))

    def __post_init__(self) -> None:
        if not 0.0 <= self.min_mass <= 1e3:
            raise IdentificationError(f'min_mass = {self.min_mass!r}: expected a number in '
                                      '[0, 1000] kg')
        if not 0.0 <= self.regularisation <= 1e-2:
            raise IdentificationError(f'regularisation = {self.regularisation!r}: expected '
                                      'a number in [0, 0.01]')
        if self.solver not in ('CLARABEL', 'SCS'):
            raise IdentificationError(f'solver = {self.solver!r}: expected CLARABEL or SCS')


@dataclass(frozen=True)
class ConsistentFit:
    """The solve's status ('optimal' when solved; cvxpy's status otherwise), the full
    vector δ (None unless solved), its base parameters β = K δ and the residual RMS
    [N·m]."""

    status: str
    delta: np.ndarray | None
    beta: np.ndarray | None
    residual_rms: float

    @property
    def ok(self) -> bool:
        return self.status in ('optimal', 'optimal_inaccurate') and self.delta is not None


def _null_projector(base: BaseParameters) -> np.ndarray:
    """The orthogonal projector onto the null space of K (the directions of δ the data
    cannot see): regularising only these leaves the fitted β unbiased."""
    _, s, vt = np.linalg.svd(base.K)
    r = int(np.sum(s > 1e-12 * s[0]))
    N = vt[r:].T
    return N @ N.T


def _pseudo_inertia_expr(cp, d, k: int):
    """J_k as a cvxpy expression of the variable δ (physical.pseudo_inertia)."""
    o = 10 * k
    m, hx, hy, hz = d[o], d[o + 1], d[o + 2], d[o + 3]
    xx, xy, yy, xz, yz, zz = (d[o + i] for i in range(4, 10))
    tr = 0.5 * (xx + yy + zz)
    return cp.bmat([[tr - xx, -xy, -xz, hx],
                    [-xy, tr - yy, -yz, hy],
                    [-xz, -yz, tr - zz, hz],
                    [hx, hy, hz, m]])


def _physical_constraints(cp, d, n: int, n_params: int, slack=None, min_mass: float = 0.0):
    eye = np.eye(4)
    cons = []
    for k in range(n):
        J = _pseudo_inertia_expr(cp, d, k)
        Js = 0.5 * (J + J.T)
        cons.append((Js + slack * eye >> 0) if slack is not None else (Js >> 0))
        if slack is None:
            cons.append(d[10 * k] >= min_mass)
    rest = d[10 * n:n_params]
    cons.append(rest + slack >= 0 if slack is not None else rest >= 0)
    return cons


def consistent_least_squares(Wb: np.ndarray, tau: np.ndarray, base: BaseParameters,
                             n_links: int, settings: ConsistentSettings = ConsistentSettings()
                             ) -> ConsistentFit:
    """The program of the module docstring. Solver trouble is a status on the result,
    never an exception; IdentificationError only for mismatched inputs."""
    import cvxpy as cp

    Wb, tau = np.asarray(Wb, dtype=float), np.asarray(tau, dtype=float).ravel()
    if Wb.shape != (tau.size, base.rank):
        raise IdentificationError(f'consistent: regressor {Wb.shape} for {tau.size} '
                                  f'torques and {base.rank} base parameters')
    Q, R = np.linalg.qr(Wb)
    y = Q.T @ tau
    n_params = base.K.shape[1]
    d = cp.Variable(n_params)
    beta = base.K @ d
    norm = float(np.linalg.norm(y)) or 1.0         # the data term starts near 1: conditioning
    objective = cp.sum_squares((R @ beta - y) / norm)
    if settings.regularisation > 0:
        objective = objective + settings.regularisation * cp.sum_squares(_null_projector(base)
                                                                         @ d)
    problem = cp.Problem(cp.Minimize(objective),
                         _physical_constraints(cp, d, n_links, n_params,
                                               min_mass=settings.min_mass))
    try:
        problem.solve(solver=settings.solver)
    except cp.error.SolverError as err:
        return ConsistentFit(f'solver error: {err}', None, None, float('nan'))
    if d.value is None or problem.status not in ('optimal', 'optimal_inaccurate'):
        return ConsistentFit(str(problem.status), None, None, float('nan'))
    delta = np.asarray(d.value, dtype=float)
    b = base.K @ delta
    r = tau - Wb @ b
    return ConsistentFit(str(problem.status), delta, b, float(np.sqrt(np.mean(r * r))))


@dataclass(frozen=True)
class Feasibility:
    """t* of the module docstring (≤ tolerance: some physical robot has these base
    parameters), the completion δ found, and the solve's status."""

    status: str
    worst: float
    delta: np.ndarray | None


def feasibility(beta: np.ndarray, base: BaseParameters, n_links: int,
                solver: str = 'CLARABEL') -> Feasibility:
    """The smallest violation t over all full vectors with these base parameters."""
    import cvxpy as cp

    n_params = base.K.shape[1]
    d = cp.Variable(n_params)
    t = cp.Variable()
    cons = [base.K @ d == np.asarray(beta, dtype=float)]
    cons += _physical_constraints(cp, d, n_links, n_params, slack=t)
    problem = cp.Problem(cp.Minimize(t + 1e-9 * cp.sum_squares(d)), cons)
    try:
        problem.solve(solver=solver)
    except cp.error.SolverError as err:
        return Feasibility(f'solver error: {err}', float('nan'), None)
    if d.value is None:
        return Feasibility(str(problem.status), float('nan'), None)
    return Feasibility(str(problem.status), float(t.value), np.asarray(d.value, dtype=float))
