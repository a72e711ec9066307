"""Elasticity-aware online MPC ([EAMPC] §3): build once, warm-started ``step(x0)``.

The NLP is the one of :mod:`flexarm_nodes.planning.formulation`. ``setup()`` builds the solver
once (the real-time SQP of :mod:`flexarm_nodes.planning.sqp` by default, fatrop over the stage
layout, or IPOPT/MUMPS over the paper's plain layout); every
``step(q)`` solves it from the shifted previous solution with x_0 = q and u_{−1} = the previous
u_0, and returns an :class:`MpcResult` — a failed or non-finite solve never raises: it yields a
safe command (the shifted previous plan, else a deceleration within a_max) flagged ``safe``.
Numeric inputs are pre-built DMs passed positionally (~0.02 ms against ~0.35 ms for keywords).

Joining a moving arm: the first step after construction or :meth:`MpcPlanner.reset` has no
previous command; u_{−1} is then the measured joint velocity (``step(q, velocity=v)``,
clipped to ±u_max; 0 when none is given), so the first command continues the motion found
within a_max instead of assuming rest. The joint box is relaxed along the fastest stop from
(q, u_{−1}) (:mod:`flexarm_nodes.planning.recovery`), so a sample starting outside the box,
or too fast to stop inside it, still has a feasible QP and steers back.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from flexarm_nodes.models.kinematics import Chain
from flexarm_nodes.planning import controllability as ctrl
from flexarm_nodes.planning import sqp
from flexarm_nodes.planning.errors import GoalRejected, PlannerNotReady, PlanningConfigError
from flexarm_nodes.planning.formulation import Nlp, build
from flexarm_nodes.planning.goal import check_configuration, validate_goal
from flexarm_nodes.planning.recovery import relaxed_box
from flexarm_nodes.planning.settings import MpcSettings

#: statuses whose iterate is used as the plan
USABLE = ('ok', 'max_iter')
#: cold-start nudge [rad] of the guess along the sign-preserving direction (see
#: controllability.tie_break_direction); only decides which way a saddle is left
TIE_BREAK = 0.01
#: fatrop's initial barrier parameter (IPOPT/fatrop default 0.1 suits cold starts only)
FATROP_MU_INIT = 1e-5


@dataclass
class MpcResult:
    """Outcome of one MPC step.

    status: 'ok' (converged), 'max_iter' (iteration limit hit, iterate used as in the paper),
        'failed' (solver error or non-finite iterate: safe command used), 'overrun' (solve
        exceeded the deadline: safe command used), 'no_goal' (idle: decelerating; also
        :meth:`MpcPlanner.observe`, which commands nothing).
    u0: the velocity command μ [rad/s] to send (always finite, within |u| ≤ u_max and the
        acceleration bound w.r.t. the previous command).
    x, u: the plan x_0..x_K (K+1, N) [rad] and u_0..u_{K−1} (K, N) [rad/s].
    cost: J of eq. (17) plus the terminal term at the plan.
    iterations, solve_time [s]: solver iteration count and wall time of the solver call.
    safe: True when u0 is a fallback (failed solve) rather than the optimum.
    controllability: F(q) (N, P) of eq. (11) at x_0; c_C: controllability cost at x_0.
    distance: ‖x_0 − x_f‖₂ [rad]; terminal_gap: ‖x_K − x_f‖_∞ of the plan [rad].
    message: solver return status text.
    """

    status: str
    u0: np.ndarray
    x: np.ndarray
    u: np.ndarray
    cost: float = float('nan')
    iterations: int = 0
    solve_time: float = 0.0
    safe: bool = False
    controllability: np.ndarray = field(default_factory=lambda: np.zeros((0, 0)))
    c_C: float = 0.0
    distance: float = 0.0
    terminal_gap: float = 0.0
    message: str = ''

    @property
    def ok(self) -> bool:
        return self.status in USABLE and not self.safe


class MpcPlanner:
    """The [EAMPC] MPC. Configure with settings and a chain (or a c_C Function), ``setup()``
    once, ``set_goal(x_f)``, then ``step(q)`` every Δt.

    chain: kinematic chain for the geometric metric (eq. 9); required unless `c_C` is given
        or β = 0 for good (then it is still used to report F(q) when available).
    c_C: optional CasADi Function q → controllability cost replacing the geometric one
        (e.g. :func:`flexarm_nodes.planning.model_metric.ModelMetric.function`).
    """

    def __init__(self, settings: MpcSettings | None = None, chain: Chain | None = None,
                 c_C: ca.Function | None = None) -> None:
        self.settings = settings or MpcSettings()
        self.chain = chain
        self._c_C_override = c_C
        self._solver = None
        self._sqp: sqp.BandedSqp | None = None
        self._goal: np.ndarray | None = None
        self.u_prev = np.zeros(self.settings.n)
        self._u_prev_known = False    # False: the next step takes u_{−1} from the measurement
        self._plan: tuple[np.ndarray, np.ndarray] | None = None
        self._fallback_steps = 0
        self.pairs: tuple[tuple[int, int], ...] = ()

    # ------------------------------------------------------------------ setup
    def setup(self) -> MpcPlanner:
        """Build the controllability cost and the NLP solver (once). Returns self."""
        s = self.settings
        F = None
        if self.chain is not None:
            if len(self.chain.actuated) != s.n:
                raise PlanningConfigError(
                    f'chain has {len(self.chain.actuated)} actuated joints, settings {s.n}')
            n_planes = len(self.chain.planes)
            if s.pairs is None:
                self.pairs = ctrl.select_pairs(self.chain, s.x_min, s.x_max)
            else:
                self.pairs = ctrl.check_pairs(s.pairs, s.n, n_planes)
            geo_c_C, F = ctrl.geometric_functions(self.chain, self.pairs, s.eps)
            self._tie_break = ctrl.tie_break_direction(self.chain, self.pairs)
        else:
            geo_c_C = None
            self._tie_break = None
        c_C = self._c_C_override if self._c_C_override is not None else geo_c_C
        if c_C is None and s.beta > 0:
            raise PlanningConfigError(
                'β > 0 needs a kinematic chain (geometric metric) or a c_C function')
        self._c_C = c_C
        self._F = F
        tip = ctrl.tip_function(self.chain) if (s.clearance and self.chain) else None
        if s.clearance and tip is None:
            raise PlanningConfigError('clearance constraints need a kinematic chain')
        self.solver_used = s.solver
        if s.solver == 'sqp' and not sqp.supported(s):
            self.solver_used = 'fatrop'   # terminal 'hard' / clearance: the NLP solver
        self._sqp = None
        if self.solver_used == 'sqp':
            self._sqp = sqp.BandedSqp(s, c_C)
            self._sqp.warm_up()
        layout = 'plain' if self.solver_used == 'ipopt' else 'stages'
        self.nlp: Nlp = build(s, c_C, layout, tip)
        if self._sqp is not None:
            self._lam_x = ca.DM.zeros(self.nlp.lbx.size)
            self._lam_g = ca.DM.zeros(self.nlp.lbg.size)
            self._w0 = np.zeros(self.nlp.lbx.size)
            self._beta = float(s.beta)
            self._solver = self._sqp
            return self
        # calc_lam_p off: the parameter multipliers are never used (saves ≈ 0.3 ms a call)
        opts: dict = {'expand': True, 'print_time': False, 'error_on_fail': False,
                      'calc_lam_p': False}
        if self.solver_used == 'fatrop':
            opts.update(self.nlp.structure)
            opts['equality'] = self.nlp.equality
            # warm-started interior point: start the barrier low and keep the shifted plan
            # where it is (bound_push/frac tiny), so a solve takes ~2 iterations
            opts['fatrop'] = {'print_level': 0, 'tol': s.tol, 'max_iter': s.max_iter,
                              'mu_init': FATROP_MU_INIT, 'bound_push': 1e-6,
                              'bound_frac': 1e-6}
        else:
            opts['ipopt'] = {'print_level': 0, 'tol': s.tol, 'max_iter': s.max_iter,
                             'linear_solver': 'mumps', 'sb': 'yes'}
        self._solver = ca.nlpsol('mpc', self.solver_used, self.nlp.nlp, opts)
        self._lbx, self._ubx = ca.DM(self.nlp.lbx), ca.DM(self.nlp.ubx)
        self._lbg, self._ubg = ca.DM(self.nlp.lbg), ca.DM(self.nlp.ubg)
        self._lam_x = ca.DM.zeros(self.nlp.lbx.size)
        self._lam_g = ca.DM.zeros(self.nlp.lbg.size)
        self._w0 = np.zeros(self.nlp.lbx.size)
        self._beta = float(s.beta)
        return self

    # ------------------------------------------------------------------ goal
    @property
    def goal(self) -> np.ndarray | None:
        return None if self._goal is None else self._goal.copy()

    def set_goal(self, x_f) -> None:
        """Set the set-point x_f (raises GoalRejected if not inside the box limits)."""
        self._goal = validate_goal(x_f, self.settings)

    def clear_goal(self) -> None:
        """Drop the goal; step() then decelerates to rest."""
        self._goal = None

    @property
    def beta(self) -> float:
        """The current β (an NLP parameter)."""
        return self._beta

    def set_beta(self, beta: float) -> None:
        """Change β at run time (no rebuild: β is an NLP parameter)."""
        if not (beta >= 0 and np.isfinite(beta)):
            raise PlanningConfigError(f'beta = {beta!r}: expected ≥ 0')
        if beta > 0 and self._c_C is None:
            raise PlanningConfigError('β > 0 needs a controllability cost')
        self._beta = float(beta)

    def reset(self, u_prev=None) -> None:
        """Forget the warm start; u_{−1} = u_prev (clipped to ±u_max), or with None the
        measured velocity of the next step (0 if that step gets none)."""
        self._plan = None
        self._u_prev_known = u_prev is not None
        self.u_prev = np.zeros(self.settings.n) if u_prev is None else \
            self._bounded(np.asarray(u_prev, float))
        self._lam_x = ca.DM.zeros(self.nlp.lbx.size)
        self._lam_g = ca.DM.zeros(self.nlp.lbg.size)
        self._fallback_steps = 0
        if self._sqp is not None:
            self._sqp.forget()

    # ------------------------------------------------------------------ metrics
    def controllability(self, q) -> np.ndarray:
        """F(q) (N, P), eq. (11); empty without a chain."""
        if self._F is None:
            return np.zeros((self.settings.n, 0))
        return np.array(self._F(ca.DM(np.asarray(q, float))))

    def controllability_cost(self, q) -> float:
        """c_C(q) as used in the cost (smoothed), 0 without a metric."""
        if self._c_C is None:
            return 0.0
        return float(self._c_C(ca.DM(np.asarray(q, float))))

    def stage_cost(self, x, u, beta: float | None = None) -> float:
        """uᵀRu + c_Q(x)(α + β c_C(x)) at the current goal (closed-loop cost bookkeeping)."""
        s = self.settings
        if self._goal is None:
            return float(np.asarray(u) @ (np.asarray(s.R) * np.asarray(u)))
        e = np.asarray(x, float) - self._goal
        cq = float(e @ (np.asarray(s.Q) * e))
        b = self._beta if beta is None else beta
        return float(np.asarray(u) @ (np.asarray(s.R) * np.asarray(u))) + \
            cq * (s.alpha + b * self.controllability_cost(x))

    # ------------------------------------------------------------------ step
    def step(self, q, deadline: float = 0.0, velocity=None) -> MpcResult:
        """Solve from the measured configuration q and return the command (never raises for
        solver trouble; raises PlannerNotReady before setup and GoalRejected for a
        non-finite or wrong-length q). A solve longer than `deadline` [s] (0 = no limit) is
        discarded like a failed one (status 'overrun', safe command). `velocity` [rad/s] is
        the measured joint velocity; it is used only as u_{−1} of the first step after
        construction or reset() (non-finite entries count as 0)."""
        if self._solver is None:
            raise PlannerNotReady('MpcPlanner.step() called before setup()')
        s = self.settings
        q = check_configuration(q, s.n, 'measured q')
        if not self._u_prev_known:
            self.u_prev = self._seed(velocity)
            self._u_prev_known = True
        if self._goal is None:
            return self._idle(q)
        box = relaxed_box(s, q, self.u_prev)
        if self._sqp is not None:
            return self._step_sqp(q, deadline, box)
        guess = self._guess(q, box)
        p = ca.DM(np.concatenate([q, self.u_prev, self._goal, [self._beta]]))
        lbx, ubx = self._lbx, self._ubx
        if np.any(box[0] < np.asarray(s.x_min)) or np.any(box[1] > np.asarray(s.x_max)):
            lo, hi = self.nlp.lbx.copy(), self.nlp.ubx.copy()
            lo[self.nlp.x_index], hi[self.nlp.x_index] = box
            lbx, ubx = ca.DM(lo), ca.DM(hi)
        t0 = time.perf_counter()
        try:
            out = self._solver(ca.DM(guess), p, lbx, ubx, self._lbg, self._ubg,
                               self._lam_x, self._lam_g)
            elapsed = time.perf_counter() - t0
            stats = self._solver.stats()
        except RuntimeError as err:  # evaluation error inside the solver
            return self._fail(q, time.perf_counter() - t0, str(err).splitlines()[0])
        w = np.array(out[0]).reshape(-1)
        message = str(stats.get('return_status', ''))
        iters = int(stats.get('iter_count', 0))
        if not np.all(np.isfinite(w)):
            return self._fail(q, elapsed, message or 'non-finite iterate', iters)
        status = 'ok' if stats.get('success', False) else (
            'max_iter' if _is_max_iter(message) else 'failed')
        if status == 'failed' and not self._plausible(w, q):
            return self._fail(q, elapsed, message, iters)
        if status == 'failed':
            status = 'max_iter'  # finite, consistent iterate: use it (paper: ≤ 25 iterations)
        if deadline > 0 and elapsed > deadline:
            res = self._fail(q, elapsed, f'overrun ({elapsed * 1e3:.1f} ms)', iters)
            res.status = 'overrun'
            return res
        x = w[self.nlp.x_index]
        u = w[self.nlp.u_index]
        self._lam_x, self._lam_g = out[3], out[4]
        u0 = self._limit(u[0])
        self._commit(u0, x, u)
        return MpcResult(status, u0, x, u, float(out[1]), iters, elapsed, False,
                         self.controllability(q), self.controllability_cost(q),
                         float(np.linalg.norm(q - self._goal)),
                         float(np.max(np.abs(x[-1] - self._goal))), message)

    def _step_sqp(self, q: np.ndarray, deadline: float, box) -> MpcResult:
        """One real-time SQP sample (see :mod:`flexarm_nodes.planning.sqp`)."""
        warm = self._plan is not None
        x_guess, _ = self._guess_xu(q, box)
        t0 = time.perf_counter()
        try:
            out = self._sqp.solve(q, self.u_prev, self._goal, self._beta, x_guess, warm=warm,
                                  box=box)
        except (RuntimeError, ValueError, FloatingPointError) as err:
            self._sqp.forget()
            return self._fail(q, time.perf_counter() - t0, str(err).splitlines()[0])
        elapsed = time.perf_counter() - t0
        if out.status == 'failed' or not (np.all(np.isfinite(out.x))
                                          and np.all(np.isfinite(out.u))):
            self._sqp.forget()
            return self._fail(q, elapsed, out.message, out.qp_iterations)
        x, u = out.x, out.u
        if deadline > 0 and elapsed > deadline:
            res = self._fail(q, elapsed, f'overrun ({elapsed * 1e3:.1f} ms)',
                             out.qp_iterations)
            res.status = 'overrun'
            self._plan = (x, u)   # late but valid: the next sample starts warm from it
            return res
        u0 = self._limit(u[0])
        self._commit(u0, x, u)
        return MpcResult(out.status, u0, x, u, self._sqp.cost(x, u, self._goal, self._beta),
                         out.qp_iterations, elapsed, False, self.controllability(q),
                         self.controllability_cost(q), float(np.linalg.norm(q - self._goal)),
                         float(np.max(np.abs(x[-1] - self._goal))), out.message)

    def fallback(self, q, reason: str = 'overrun') -> MpcResult:
        """The safe command when a solve cannot be used (e.g. it overran its period): the
        shifted previous plan while it lasts, else a deceleration to rest within a_max."""
        q = np.asarray(q, float)
        return self._fail(q, 0.0, reason)

    def observe(self, q) -> MpcResult:
        """A 'no_goal' result at q that commands nothing and changes no state (for a caller
        that publishes nothing before its first goal); u0 is zero."""
        s = self.settings
        q = check_configuration(q, s.n, 'measured q')
        return MpcResult('no_goal', np.zeros(s.n), np.repeat(q[None, :], s.horizon + 1, axis=0),
                         np.zeros((s.horizon, s.n)), 0.0, 0, 0.0, False, self.controllability(q),
                         self.controllability_cost(q), 0.0, 0.0, 'no goal yet: nothing commanded')

    # ------------------------------------------------------------------ internals
    def _guess(self, q: np.ndarray, box) -> np.ndarray:
        w = self._w0.copy()
        x, u = self._guess_xu(q, box)
        w[self.nlp.x_index] = x
        w[self.nlp.u_index] = u
        if self.nlp.p_index.size:
            w[self.nlp.p_index] = np.vstack([self.u_prev[None, :], u])
        if self.nlp.s_index.size:
            w[self.nlp.s_index] = np.abs(x[-1] - self._goal) + 1e-3
        return w

    def _guess_xu(self, q: np.ndarray, box) -> tuple[np.ndarray, np.ndarray]:
        """Initial guess: the shifted previous plan moved to start at q, else (cold) q held
        over the horizon, nudged along the tie-break direction; inside the (relaxed) box."""
        n, K = self.settings.n, self.settings.horizon
        if self._plan is None:
            x = np.repeat(q[None, :], K + 1, axis=0)
            u = np.zeros((K, n))
            if self._tie_break is not None and self._beta > 0 and TIE_BREAK > 0:
                d = np.array(self._tie_break(ca.DM(q))).reshape(-1)
                x[1:] += TIE_BREAK * d[None, :]
        else:
            xp, up = self._plan
            x = np.vstack([xp[1:], xp[-1:]])
            x += (q - x[0])[None, :]
            u = np.vstack([up[1:], up[-1:]])
        return np.clip(x, box[0], box[1]), u

    def _plausible(self, w: np.ndarray, q: np.ndarray) -> bool:
        x = w[self.nlp.x_index]
        return bool(np.max(np.abs(x[0] - q)) < 1e-6)

    def _limit(self, u0: np.ndarray) -> np.ndarray:
        """Clamp to |u| ≤ u_max and |u − u_{−1}| ≤ Δt a_max (guards solver tolerance); a
        non-finite entry becomes the deceleration of that joint."""
        s = self.settings
        umax, da = np.asarray(s.u_max), s.dt * np.asarray(s.a_max)
        u0 = np.where(np.isfinite(u0), u0, self._decelerate())
        u0 = np.clip(u0, self.u_prev - da, self.u_prev + da)
        return np.clip(u0, -umax, umax)

    def _bounded(self, u: np.ndarray) -> np.ndarray:
        """u with non-finite entries 0, clipped to ±u_max."""
        umax = np.asarray(self.settings.u_max)
        u = np.asarray(u, float).reshape(-1)
        if u.size != self.settings.n:
            raise GoalRejected(f'u_prev: expected {self.settings.n} joint velocities, '
                               f'got {u.size}')
        return np.clip(np.where(np.isfinite(u), u, 0.0), -umax, umax)

    def _seed(self, velocity) -> np.ndarray:
        """u_{−1} of a first step: the measured velocity (bounded), else 0."""
        if velocity is None:
            return np.zeros(self.settings.n)
        try:
            return self._bounded(np.asarray(velocity, float))
        except (TypeError, ValueError, GoalRejected):
            return np.zeros(self.settings.n)

    def _commit(self, u0, x, u) -> None:
        self.u_prev = u0.copy()
        self._plan = (x, u)
        self._fallback_steps = 0

    def _idle(self, q: np.ndarray) -> MpcResult:
        s = self.settings
        u0 = self._decelerate()
        self.u_prev = u0
        self._plan = None
        n, K = s.n, s.horizon
        return MpcResult('no_goal', u0, np.repeat(q[None, :], K + 1, axis=0), np.zeros((K, n)),
                         0.0, 0, 0.0, False, self.controllability(q),
                         self.controllability_cost(q), 0.0, 0.0, 'no goal')

    def _decelerate(self) -> np.ndarray:
        da = self.settings.dt * np.asarray(self.settings.a_max)
        return np.sign(self.u_prev) * np.maximum(np.abs(self.u_prev) - da, 0.0)

    def _fail(self, q: np.ndarray, elapsed: float, message: str, iters: int = 0) -> MpcResult:
        s = self.settings
        n, K = s.n, s.horizon
        self._fallback_steps += 1
        if self._plan is not None and self._fallback_steps < K:
            xp, up = self._plan
            u0 = self._limit(up[min(1, len(up) - 1)])
            x = np.vstack([xp[1:], xp[-1:]])
            u = np.vstack([up[1:], up[-1:]])
            self._plan = (x, u)
        else:
            u0 = self._decelerate()
            self._plan = None
            x, u = np.repeat(q[None, :], K + 1, axis=0), np.zeros((K, n))
        u0 = np.where(np.isfinite(u0), u0, 0.0)
        self.u_prev = u0.copy()
        self._lam_x = ca.DM.zeros(self.nlp.lbx.size)
        self._lam_g = ca.DM.zeros(self.nlp.lbg.size)
        if self._sqp is not None:
            self._sqp.forget()
        goal = self._goal if self._goal is not None else q
        return MpcResult('failed', u0, x, u, float('nan'), iters, elapsed, True,
                         self.controllability(q), self.controllability_cost(q),
                         float(np.linalg.norm(q - goal)), float('nan'), message)


def _is_max_iter(message: str) -> bool:
    m = message.lower()
    return 'maximum' in m and 'iter' in m or 'max_iter' in m


__all__ = ['MpcPlanner', 'MpcResult', 'MpcSettings', 'GoalRejected']
