"""Closed-loop runs of the planner with an ideal inner loop ([EAMPC] §3.1 assumption).

The inner cascade is assumed to track the commanded velocity exactly over each period:

    q_{n+1} = q_n + Δt μ_n,   μ_n = u_0*(q_n)                (eqs. 5b, 8)

so a run isolates the planner. The closed-loop cost is Σ_n [μ_nᵀRμ_n + c(q_n)] of eq. (17)
along the executed motion (β as configured for the run, the same for every solver).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.planning.mpc import MpcPlanner, MpcResult


@dataclass
class ClosedLoopRun:
    """Executed motion: t (M,), q (M, N), u (M, N) commands, per-step results and cost."""

    t: np.ndarray
    q: np.ndarray
    u: np.ndarray
    f: np.ndarray           # (M, N, P) controllability along the run
    solve_times: np.ndarray
    iterations: np.ndarray
    statuses: list[str]
    cost: float
    reached_at: float       # first time ‖q − x_f‖_∞ < tolerance (nan if never)


def run(planner: MpcPlanner, q0, goal, duration: float, *, reach_tol: float = 1e-2,
        cost_beta: float | None = None, velocity0=None) -> ClosedLoopRun:
    """Simulate `duration` seconds from q0 towards `goal` (fresh warm start, as a planner
    started then). `velocity0` [rad/s] is the arm's velocity at q0 (default rest): the
    planner's first step takes it as u_{−1}, as after a restart on a moving arm."""
    s = planner.settings
    planner.reset()
    planner.set_goal(goal)
    q = np.asarray(q0, float).copy()
    steps = int(round(duration / s.dt))
    qs, us, fs, times, iters, statuses = [], [], [], [], [], []
    cost = 0.0
    reached = float('nan')
    for n in range(steps):
        res: MpcResult = planner.step(q, velocity=velocity0 if n == 0 else None)
        qs.append(q.copy())
        us.append(res.u0.copy())
        fs.append(res.controllability)
        times.append(res.solve_time)
        iters.append(res.iterations)
        statuses.append(res.status)
        cost += planner.stage_cost(q, res.u0, cost_beta)
        if np.isnan(reached) and np.max(np.abs(q - planner.goal)) < reach_tol:
            reached = n * s.dt
        q = q + s.dt * res.u0
    return ClosedLoopRun(np.arange(steps) * s.dt, np.array(qs), np.array(us), np.array(fs),
                         np.array(times), np.array(iters), statuses, cost, reached)
