"""The joint box of eq. (3) relaxed along the fastest stop, so every sample's QP is feasible.

The planner plans from the measured q and the previous command u_{−1}. When q lies outside
the box x_min ≤ x ≤ x_max (an arm that was pushed or whipped beyond it, a planner restarted
there) or the arm cannot stop inside the box within the acceleration bound (6), no plan
satisfies the box: eq. (3) together with x_0 = q is infeasible and the interior point reports
rows violated by the distance to the box. The fastest stop

    u_k = sign(u_{−1}) · max(|u_{−1}| − (k + 1) Δt a_max, 0),    x_{k+1} = x_k + Δt u_k,
    x_0 = q,  |u_{−1}| ≤ u_max

satisfies (3)'s velocity bound and (6) by construction, so the box per stage

    min(x_min, x_k^stop) ≤ x_k ≤ max(x_max, x_k^stop)                        (3')

keeps the problem feasible from any (q, u_{−1}). It equals (3) wherever the stop stays
inside the box (the normal case), and it relaxes only towards the side the arm already is
on, by no more than it must: any plan goes at least as far out as the fastest stop does. The
cost then pulls the plan back towards the goal (which lies inside the box).
"""
from __future__ import annotations

import numpy as np

from flexarm_nodes.planning.settings import MpcSettings


def stopping_path(settings: MpcSettings, q, u_prev) -> tuple[np.ndarray, np.ndarray]:
    """The fastest stop of the module docstring: x (K+1, N) [rad], u (K, N) [rad/s].

    u_prev is clipped to ±u_max first (the planner never commands more)."""
    s = settings
    K = s.horizon
    umax, amax = np.asarray(s.u_max), np.asarray(s.a_max)
    u_prev = np.clip(np.asarray(u_prev, float), -umax, umax)
    k = np.arange(1, K + 1)[:, None]
    u = np.sign(u_prev) * np.maximum(np.abs(u_prev) - k * s.dt * amax, 0.0)
    x = np.vstack([np.asarray(q, float)[None, :], q + s.dt * np.cumsum(u, axis=0)])
    return x, u


def relaxed_box(settings: MpcSettings, q, u_prev) -> tuple[np.ndarray, np.ndarray]:
    """Bounds (lo, hi), each (K+1, N) [rad], of eq. (3') for x_0..x_K."""
    x, _ = stopping_path(settings, q, u_prev)
    lo = np.minimum(np.asarray(settings.x_min), x)
    hi = np.maximum(np.asarray(settings.x_max), x)
    return lo, hi
