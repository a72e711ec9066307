"""Chebyshev-collocation trajectory optimisation ([Liang2024] §3, eqs. 14–21; ROS-free).

A given joint trajectory q_p(t), 0 ≤ t ≤ t_f (e.g. a Cartesian line through inverse
kinematics, offline/cartesian_line.py) is re-planned with the same duration:

1. **Discretisation** (eq. 14): the N + 1 Chebyshev–Gauss–Lobatto nodes T_k over [0, t_f]
   (planning/chebyshev.py). The initial guess is the rest-to-rest least-squares polynomial
   fit of the original (:func:`rest_to_rest_fit`; the plain interpolant of q_p(T_k) does
   not rest at the ends).
2. **NLP** (eqs. 15–18), solved by IPOPT through casadi. Decision variables at the nodes:
   the state x_k = (q_k, q̇_k) and the control u_k = τ_k. With the CGL differentiation
   matrix D and d/dt = (2 / t_f) D (eq. 15):

       q̇ = (2/t_f) D q,   q̈ = (2/t_f) D q̇                 (collocation)
       u_k = DYN(q_k, q̇_k, q̈_k)                            (eq. 18, inverse dynamics)
       J = Σ_{k=1..N} u̇_kᵀ W u̇_k,   u̇ = (2/t_f) D u        (eq. 17)

   subject to q_0, q_N fixed, q̇_0 = q̇_N = 0, position, velocity and acceleration limits at
   every node. Added to the paper's list (docs/collocation.md):
   - q̈_0 = q̈_N = 0: a trajectory file starts and ends at rest;
   - unless `path_tolerance` is None, the flange within a box of ±`path_tolerance` around
     the original's point at the same time, P(t_m), and (unless `orientation_tolerance` is
     None) its rotation within ±`orientation_tolerance` about each axis, at
     `checks_per_interval` points per CGL interval (the paper's "consistency with the
     original trajectory"; without it the cheapest torque rate leaves the line by 0.2 m);
   - a joint the original holds still is held still (otherwise the light wrist joints,
     almost free in J, swing between the nodes).
   W = diag(B_j + M_jj(q_0)) / max_j(·): the joint inertias at the start pose, as the paper
   asks ("the greater the inertia, the greater the weight"), normalised; J is divided by its
   value at the initial guess so that IPOPT sees O(1) numbers.
3. **Barycentric interpolation** (eqs. 19–20) of q, q̇ = (2/t_f) D q and q̈ = (2/t_f)² D² q
   back to the control rate (the same sample times as the original).
4. **Path deviation** (eq. 21): ε(t) = ‖P(t) − KINE(q̂(t))‖ of the flange at the control
   rate, P(t) = KINE(q_p(t)); the maximum is reported.

The solver outcome is a status on the result ('ok', 'max_iter', 'failed'), never an
exception; bad settings are a CollocationError before any work.
"""
from __future__ import annotations

import math
import time
from dataclasses import dataclass

import casadi as ca
import numpy as np

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.planning.casadi_dynamics import frame_placement
from flexarm_nodes.planning.chebyshev import (
    barycentric,
    cgl_nodes,
    cgl_times,
    cgl_weights,
    differentiation_matrix,
    interpolate_in_time,
)
from flexarm_nodes.planning.errors import PlanningConfigError


class CollocationError(PlanningConfigError):
    """Collocation settings or inputs that cannot be planned; one line naming the value and
    the accepted range."""


@dataclass(frozen=True)
class CollocationSettings:
    """Settings of the collocation planner.

    n_intervals: N, the number of CGL intervals (N + 1 nodes; [Liang2024] uses 12), 4 .. 40.
    path_tolerance: largest flange distance from the original path at the interior nodes [m]
        (None: no path constraint, the paper's problem as printed), 1e-6 .. 1 m.
    max_iter: IPOPT iteration limit (the paper stops at 10; 1 .. 3000).
    tol: IPOPT convergence tolerance (1e-12 .. 1e-2).
    orientation_tolerance: largest flange rotation from the original's [rad] at the same
        points, about each axis (small angles), 1e-6 .. 1 rad; None: free (then the
        cheapest torque rate tilts the tool by up to 1.5 rad on the [Liang2024] line,
        docs/collocation.md). Position and orientation both tight pin a six-joint arm to
        the original at every check point; a low N cannot follow then (IPOPT reports the
        problem infeasible; the status says so).
    checks_per_interval: the path constraints hold at this many times per CGL interval,
        at equal fractions of it (1: at the interior nodes, where the paper puts its zero
        error; more: also between them, the interpolant being linear in the node values),
        1 .. 20.
    frame: the pinocchio frame whose path is kept and measured (eq. 21).
    """

    n_intervals: int = 12
    path_tolerance: float | None = 2e-3
    max_iter: int = 500
    tol: float = 1e-8
    orientation_tolerance: float | None = 1e-2
    checks_per_interval: int = 4
    frame: str = 'flange_tip'

    def __post_init__(self) -> None:
        n = self.n_intervals
        if isinstance(n, bool) or not isinstance(n, int) or not 4 <= n <= 40:
            raise CollocationError(f'N = {n!r}: expected an integer in [4, 40]')
        tol = self.path_tolerance
        if tol is not None and not (math.isfinite(tol) and 1e-6 <= tol <= 1.0):
            raise CollocationError(f'path tolerance {tol!r} m: expected a value in [1e-06, 1]'
                                   ' m (or none)')
        rt = self.orientation_tolerance
        if rt is not None and not (math.isfinite(rt) and 1e-6 <= rt <= 1.0):
            raise CollocationError(f'orientation tolerance {rt!r} rad: expected a value in '
                                   '[1e-06, 1] rad')
        c = self.checks_per_interval
        if isinstance(c, bool) or not isinstance(c, int) or not 1 <= c <= 20:
            raise CollocationError(f'checks per interval {c!r}: expected an integer in '
                                   '[1, 20]')
        if isinstance(self.max_iter, bool) or not isinstance(self.max_iter, int) \
                or not 1 <= self.max_iter <= 3000:
            raise CollocationError(f'max_iter = {self.max_iter!r}: expected an integer in '
                                   '[1, 3000]')
        if not (math.isfinite(self.tol) and 1e-12 <= self.tol <= 1e-2):
            raise CollocationError(f'tol = {self.tol!r}: expected a value in [1e-12, 0.01]')


@dataclass(frozen=True)
class NodeLimits:
    """Per-joint limits enforced at the nodes: positions (n, 2) [rad], |q̇| ≤ velocity [rad/s],
    |q̈| ≤ acceleration [rad/s²]."""

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray


@dataclass(frozen=True)
class CollocationResult:
    """Outcome of one solve. status: 'ok' (converged), 'max_iter' (the limit was reached; the
    last iterate is used, as the paper does), 'failed' (no usable iterate; `trajectory` is
    the original). Node values (N + 1, n): times, q, q̇, q̈, u; J and J at the initial guess
    (both divided by the latter: J_initial = 1); `trajectory` at the original's sample
    times; `deviation` ε(t) [m] (eq. 21) at those times and its maximum."""

    status: str
    message: str
    iterations: int
    solve_time: float
    node_times: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    u: np.ndarray
    objective: float
    weights: np.ndarray
    trajectory: Trajectory
    deviation: np.ndarray

    @property
    def max_deviation(self) -> float:
        return float(np.max(self.deviation)) if self.deviation.size else 0.0


def inertia_weights(model, q0, armature=None) -> np.ndarray:
    """W's diagonal: (B_j + M_jj(q0)) / max (module docstring)."""
    import pinocchio as pin

    d = model.createData()
    M = pin.crba(model, d, np.asarray(q0, dtype=float))
    w = np.diag(M).copy()
    if armature is not None:
        w = w + np.asarray(armature, dtype=float)
    return w / np.max(w)


def flange_path(model, frame: str, positions: np.ndarray) -> np.ndarray:
    """KINE(q) of `frame` for each row of `positions` [m] (rigid forward kinematics)."""
    import pinocchio as pin

    d = model.createData()
    fid = model.getFrameId(frame)
    out = np.zeros((positions.shape[0], 3))
    for k, q in enumerate(np.asarray(positions, dtype=float)):
        pin.framesForwardKinematics(model, d, q)
        out[k] = d.oMf[fid].translation
    return out


def _sample(traj: Trajectory, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    times = np.asarray(traj.times, dtype=float)
    P, V = np.asarray(traj.positions, float), np.asarray(traj.velocities, float)
    q = np.column_stack([np.interp(t, times, P[:, j]) for j in range(P.shape[1])])
    v = np.column_stack([np.interp(t, times, V[:, j]) for j in range(V.shape[1])])
    return q, v


def rest_to_rest_fit(original: Trajectory, n_intervals: int) -> np.ndarray:
    """Node values (N + 1, n) of the degree-N polynomial closest to the original's
    positions at all its samples (least squares) with the original's end positions and
    q̇ = q̈ = 0 at both ends: the NLP's initial guess, which meets every equality constraint
    (the plain interpolant of the original does not rest at the ends). Solved from the KKT
    system of the equality-constrained least-squares problem."""
    t = np.asarray(original.times, dtype=float)
    P = np.asarray(original.positions, dtype=float)
    N, tf = int(n_intervals), float(t[-1])
    L = barycentric(cgl_nodes(N), cgl_weights(N), np.eye(N + 1), 2.0 * t / tf - 1.0)
    D = differentiation_matrix(N) * (2.0 / tf)
    D2 = D @ D
    e = np.eye(N + 1)
    A = np.vstack([e[0], e[N], D[0], D[N], D2[0], D2[N]])
    K = np.block([[2 * L.T @ L, A.T], [A, np.zeros((6, 6))]])
    out = np.zeros((N + 1, P.shape[1]))
    for j in range(P.shape[1]):
        b = np.array([P[0, j], P[-1, j], 0.0, 0.0, 0.0, 0.0])
        out[:, j] = np.linalg.lstsq(K, np.concatenate([2 * L.T @ P[:, j], b]),
                                    rcond=None)[0][:N + 1]
    return out


def optimise(original: Trajectory, dynamics, model, limits: NodeLimits,
             settings: CollocationSettings = CollocationSettings(),
             weights: np.ndarray | None = None) -> CollocationResult:
    """Re-plan `original` (rest to rest, velocities given) by Chebyshev collocation (module
    docstring). dynamics: a source with ``symbolic(q, qd, qdd)`` (planning/casadi_dynamics.py);
    model: the pinocchio model for the path (forward kinematics of settings.frame); weights:
    W's diagonal (default :func:`inertia_weights` at the start, without armature)."""
    t_orig = np.asarray(original.times, dtype=float)
    P0 = np.asarray(original.positions, dtype=float)
    n = P0.shape[1]
    if original.velocities is None or t_orig.size < 2 or t_orig[0] != 0.0:
        raise CollocationError('original trajectory: expected times from 0 and velocities')
    if not model.existFrame(settings.frame):
        raise CollocationError(f'frame {settings.frame!r}: not in the robot model')
    tf = float(t_orig[-1])
    N = settings.n_intervals
    Tk = cgl_times(N, tf)
    D = differentiation_matrix(N) * (2.0 / tf)
    q_guess = rest_to_rest_fit(original, N)
    v_guess = D @ q_guess
    W = inertia_weights(model, P0[0]) if weights is None else np.asarray(weights, float)
    path_orig = flange_path(model, settings.frame, P0)

    opti = ca.Opti()
    Q = opti.variable(N + 1, n)
    QD = opti.variable(N + 1, n)
    U = opti.variable(N + 1, n)
    Dm = ca.DM(D)
    QDD = Dm @ QD
    opti.subject_to(QD == Dm @ Q)
    qs, qds, qdds = ca.SX.sym('q', n), ca.SX.sym('qd', n), ca.SX.sym('qdd', n)
    dyn = ca.Function('dyn', [qs, qds, qdds], [dynamics.symbolic(qs, qds, qdds)])
    for k in range(N + 1):
        opti.subject_to(U[k, :].T == dyn(Q[k, :].T, QD[k, :].T, QDD[k, :].T))
    opti.subject_to(Q[0, :] == P0[0][None, :])
    opti.subject_to(Q[N, :] == P0[-1][None, :])
    for k in (0, N):
        opti.subject_to(QD[k, :] == 0)
        opti.subject_to(QDD[k, :] == 0)
    lo, hi = limits.position[:, 0], limits.position[:, 1]
    for j in np.flatnonzero(np.ptp(P0, axis=0) <= 1e-9):
        opti.subject_to(Q[:, int(j)] == P0[0, int(j)])     # a joint the original holds
    for j in range(n):
        if np.isfinite(lo[j]):
            opti.subject_to(Q[:, j] >= lo[j])
        if np.isfinite(hi[j]):
            opti.subject_to(Q[:, j] <= hi[j])
        opti.subject_to(opti.bounded(-limits.velocity[j], QD[1:N, j], limits.velocity[j]))
        opti.subject_to(opti.bounded(-limits.acceleration[j], QDD[1:N, j],
                                     limits.acceleration[j]))
    if settings.path_tolerance is not None:
        _path_constraints(opti, Q, original, model, settings, tf)
    UD = Dm @ U
    Wd = ca.DM(np.diag(W))
    cost = 0
    for k in range(1, N + 1):
        cost = cost + UD[k, :] @ Wd @ UD[k, :].T
    u_guess = np.array([np.asarray(dyn(q_guess[k], v_guess[k],
                                       (D @ v_guess)[k])).reshape(-1) for k in range(N + 1)])
    ud_guess = D @ u_guess
    scale = float(np.sum((ud_guess[1:] ** 2) * W[None, :]))
    scale = scale if scale > 0 else 1.0
    opti.minimize(cost / scale)
    opti.set_initial(Q, q_guess)
    opti.set_initial(QD, v_guess)
    opti.set_initial(U, u_guess)
    opti.solver('ipopt', {'print_time': False,
                          'expand': bool(getattr(dynamics, 'expandable', False))},
                {'print_level': 0, 'max_iter': settings.max_iter, 'tol': settings.tol,
                 'sb': 'yes'})
    t0 = time.perf_counter()
    try:
        sol = opti.solve()
        status, message, values = 'ok', 'converged', sol.value
        stats = sol.stats()
    except RuntimeError as err:
        stats = opti.stats()
        message = str(stats.get('return_status', err))
        status = 'max_iter' if 'Maximum_Iterations' in message else 'failed'
        values = opti.debug.value
    elapsed = time.perf_counter() - t0
    iters = int(stats.get('iter_count', 0))
    q_n = np.asarray(values(Q), dtype=float).reshape(N + 1, n)
    if status == 'failed' or not np.all(np.isfinite(q_n)):
        return CollocationResult('failed', message, iters, elapsed, Tk, q_guess, v_guess,
                                 D @ v_guess, u_guess, 1.0, W, original,
                                 np.zeros(t_orig.size))
    qd_n = D @ q_n
    qdd_n = D @ qd_n
    u_n = np.asarray(values(U), dtype=float).reshape(N + 1, n)
    J = float(values(cost)) / scale
    traj = _interpolated(original.joint_names, q_n, qd_n, qdd_n, tf, t_orig, P0)
    dev = np.linalg.norm(flange_path(model, settings.frame, traj.positions) - path_orig,
                         axis=1)
    return CollocationResult(status, message, iters, elapsed, Tk, q_n, qd_n, qdd_n, u_n, J, W,
                             traj, dev)


def _path_constraints(opti, Q, original: Trajectory, model, settings: CollocationSettings,
                      tf: float) -> None:
    """|p(q̂(t_m)) − P(t_m)| ≤ tol and |ω| ≤ tol_R element by element, with ω the small
    rotation vector of R_pᵀ R (vee of its skew part; only with an orientation tolerance),
    at the check times t_m, q̂(t_m) = Σ_j l_j(t_m) q_j (eq. 19, linear in the node values).
    Boxes rather than norms: a squared norm has no gradient at zero deviation, which IPOPT
    handles badly."""
    import pinocchio as pin

    N = settings.n_intervals
    c = settings.checks_per_interval
    # c points per interval at equal fractions of each CGL interval (c = 1: the nodes)
    Tk = cgl_times(N, tf)
    t_m = np.concatenate([Tk[k] + (Tk[k + 1] - Tk[k]) * np.arange(c) / c
                          for k in range(N)])[1:]
    L = barycentric(cgl_nodes(N), cgl_weights(N), np.eye(N + 1), 2.0 * t_m / tf - 1.0)
    q_ref, _ = _sample(original, t_m)
    n = q_ref.shape[1]
    qs = ca.SX.sym('q', n)
    R, p = frame_placement(model, settings.frame, qs)
    pose = ca.Function('pose', [qs], [R, p])
    d = model.createData()
    fid = model.getFrameId(settings.frame)
    tol = settings.path_tolerance
    rot = settings.orientation_tolerance
    Lm = ca.DM(L)
    Qm = Lm @ Q
    for i in range(t_m.size):
        pin.framesForwardKinematics(model, d, q_ref[i])
        ref = d.oMf[fid]
        r_vec, p_vec = pose(Qm[i, :].T)
        e = p_vec - ca.DM(ref.translation)
        opti.subject_to(opti.bounded(-tol, e, tol))
        if rot is None:
            continue
        E = ca.DM(np.asarray(ref.rotation)).T @ r_vec      # R_pᵀ R ≈ I + [ω]ₓ
        er = 0.5 * ca.vertcat(E[2, 1] - E[1, 2], E[0, 2] - E[2, 0], E[1, 0] - E[0, 1])
        opti.subject_to(opti.bounded(-rot, er, rot))


def _interpolated(names, q_n, qd_n, qdd_n, tf: float, t: np.ndarray, P0: np.ndarray
                  ) -> Trajectory:
    """Barycentric interpolation of the node values at times t (eqs. 19–20); the end points
    are the original's exactly, at rest."""
    Q = interpolate_in_time(q_n, tf, t)
    V = interpolate_in_time(qd_n, tf, t)
    A = interpolate_in_time(qdd_n, tf, t)
    Q[0], Q[-1] = P0[0], P0[-1]
    V[0] = V[-1] = 0.0
    A[0] = A[-1] = 0.0
    return Trajectory(tuple(names), t.copy(), Q, V, A)
