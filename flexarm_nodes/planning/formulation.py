"""The NLP of [EAMPC] §3 built in CasADi, in two layouts of the same problem.

Problem (eqs. 5, 6, 13, 14, 16, 17, 18), with p = (q, u_{−1}, x_f, β):

    min  Σ_{k=0}^{K−1} [ u_kᵀ R u_k + c_Q(x_k) (α + β c_C(x_k)) ]  + T(x_K)
    s.t. x_{k+1} = x_k + Δt u_k                     (5b, Euler)
         x_min ≤ x_k ≤ x_max,  |u_k| ≤ u_max          (3)
         |u_k − u_{k−1}| ≤ Δt a_max,  u_{−1} given    (6)
         x_0 = q                                      (5e)
         ‖p_tip(x_k) − c‖² ≥ r²  for every clearance sphere (c, r)   (5d, optional)

Terminal T: 'hard' adds x_K = x_f (eq. 18); 'l1' adds the exact penalty w·Σ|x_K − x_f| via
slacks s ≥ |x_K − x_f| (always feasible; identical minimiser to 'hard' when that is feasible and
w > ‖λ‖_∞ of its multipliers, Nocedal & Wright Thm. 17.3); 'none' nothing.

Layouts:
- ``plain`` (paper-faithful, for IPOPT): w = (x_0..x_K, u_0..u_{K−1}, s).
- ``stages`` (for fatrop's Riccati recursion): stage k holds states (x_k, p_k = u_{k−1}) and
  controls u_k (stage K: the slacks s), so the rate constraint (6) becomes a stage-local path
  constraint u_k − p_k and the dynamics are the gap-closing x_{k+1} = x_k + Δt u_k,
  p_{k+1} = u_k. Same minimiser; only the variable order and the copies p_k differ.
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from flexarm_nodes.planning.settings import MpcSettings


@dataclass
class Nlp:
    """A built NLP with constant bounds and index maps (all numeric parts pre-built)."""

    nlp: dict
    lbx: np.ndarray
    ubx: np.ndarray
    lbg: np.ndarray
    ubg: np.ndarray
    equality: list[bool]
    x_index: np.ndarray      # (K+1, N) positions of x_k in w
    u_index: np.ndarray      # (K, N) positions of u_k in w
    p_index: np.ndarray      # (K+1, N) positions of p_k in w (stages layout; empty otherwise)
    s_index: np.ndarray      # (N,) slack positions (empty unless terminal 'l1')
    structure: dict          # fatrop structure options (stages layout)
    n_params: int


def stage_cost(settings: MpcSettings, c_C: ca.Function | None):
    """c(x, u, x_f, β) = uᵀRu + c_Q(x)(α + β c_C(x))  (eqs. 13, 14, 16)."""
    R = ca.DM(np.diag(settings.R))
    Q = ca.DM(np.diag(settings.Q))

    def cost(x, u, xf, beta):
        e = x - xf
        cq = ca.mtimes([e.T, Q, e])
        weight = settings.alpha + (beta * c_C(x) if c_C is not None else 0)
        out = cq * weight
        if u is not None:
            out = out + ca.mtimes([u.T, R, u])
        return out

    return cost


def _clearance(settings: MpcSettings, tip: ca.Function | None, x):
    rows = []
    for cx, cy, cz, r in settings.clearance:
        d = tip(x) - ca.DM([cx, cy, cz])
        rows.append((ca.sumsqr(d), r * r))
    return rows


def build(settings: MpcSettings, c_C: ca.Function | None, layout: str,
          tip: ca.Function | None = None) -> Nlp:
    """Build the NLP of the module docstring in `layout` ('plain' or 'stages')."""
    n, K, dt = settings.n, settings.horizon, settings.dt
    P = ca.MX.sym('p', 3 * n + 1)
    q0, u_prev, xf, beta = P[:n], P[n:2 * n], P[2 * n:3 * n], P[3 * n]
    cost = stage_cost(settings, c_C)
    xlo, xhi = list(settings.x_min), list(settings.x_max)
    umax = list(settings.u_max)
    da = [dt * a for a in settings.a_max]
    inf = float('inf')
    l1 = settings.terminal == 'l1'
    w, lbw, ubw, g, lbg, ubg, eq = [], [], [], [], [], [], []
    pos = {'x': [], 'u': [], 'p': [], 's': []}
    counter = [0]

    def var(kind, name, lo, hi):
        v = ca.MX.sym(name, n)
        w.append(v)
        lbw.extend(lo)
        ubw.extend(hi)
        pos[kind].append(list(range(counter[0], counter[0] + n)))
        counter[0] += n
        return v

    def con(expr, lo, hi, is_eq):
        g.append(expr)
        lbg.extend(lo)
        ubg.extend(hi)
        eq.extend([is_eq] * expr.shape[0])

    def clearance_rows(x):
        for d2, r2 in _clearance(settings, tip, x):
            con(d2, [r2], [inf], False)

    J = 0
    structure = {}
    if layout == 'plain':
        X = [var('x', f'x{k}', xlo, xhi) for k in range(K + 1)]
        U = [var('u', f'u{k}', [-v for v in umax], umax) for k in range(K)]
        S = var('s', 's', [0.0] * n, [inf] * n) if l1 else None
        con(X[0] - q0, [0.0] * n, [0.0] * n, True)
        for k in range(K):
            con(X[k + 1] - X[k] - dt * U[k], [0.0] * n, [0.0] * n, True)
            prev = u_prev if k == 0 else U[k - 1]
            con(U[k] - prev, [-v for v in da], da, False)
            J = J + cost(X[k], U[k], xf, beta)
            if k > 0:
                clearance_rows(X[k])
        clearance_rows(X[K])
        J = J + _terminal(settings, X[K], xf, S, con)
    elif layout == 'stages':
        nx, nu, ng = [], [], []
        X = var('x', 'x0', xlo, xhi)
        Pk = var('p', 'p0', [-inf] * n, [inf] * n)
        for k in range(K + 1):
            nx.append(2 * n)
            if k < K:
                Uk = var('u', f'u{k}', [-v for v in umax], umax)
                # gap-closing rows first (fatrop ordering), then the stage's path rows
                Xn = ca.MX.sym(f'x{k + 1}', n)
                Pn = ca.MX.sym(f'p{k + 1}', n)
                con(Xn - X - dt * Uk, [0.0] * n, [0.0] * n, True)
                con(Pn - Uk, [0.0] * n, [0.0] * n, True)
                rows = len(lbg)
                if k == 0:
                    con(X - q0, [0.0] * n, [0.0] * n, True)
                    con(Pk - u_prev, [0.0] * n, [0.0] * n, True)
                else:
                    clearance_rows(X)
                con(Uk - Pk, [-v for v in da], da, False)
                ng.append(len(lbg) - rows)
                nu.append(n)
                J = J + cost(X, Uk, xf, beta)
                # register next-stage states in w order
                w.append(Xn)
                lbw.extend(xlo)
                ubw.extend(xhi)
                pos['x'].append(list(range(counter[0], counter[0] + n)))
                counter[0] += n
                w.append(Pn)
                lbw.extend([-inf] * n)
                ubw.extend([inf] * n)
                pos['p'].append(list(range(counter[0], counter[0] + n)))
                counter[0] += n
                X, Pk = Xn, Pn
            else:
                rows = len(lbg)
                clearance_rows(X)
                S = var('s', 's', [0.0] * n, [inf] * n) if l1 else None
                nu.append(n if l1 else 0)
                J = J + _terminal(settings, X, xf, S, con)
                ng.append(len(lbg) - rows)
        # w order: x_0, p_0, u_0, x_1, p_1, u_1, ..., x_K, p_K, (s) – fatrop's stage order
        structure = {'structure_detection': 'manual', 'N': K, 'nx': nx, 'nu': nu, 'ng': ng}
    else:
        raise ValueError(f'unknown layout {layout!r}')
    nlp = {'x': ca.vertcat(*w), 'p': P, 'f': J, 'g': ca.vertcat(*g)}
    idx = {k: np.array(v, dtype=int).reshape(-1, n) if v else np.zeros((0, n), int)
           for k, v in pos.items()}
    return Nlp(nlp, np.array(lbw, float), np.array(ubw, float), np.array(lbg, float),
               np.array(ubg, float), eq, idx['x'], idx['u'], idx['p'],
               idx['s'].reshape(-1), structure, 3 * n + 1)


def _terminal(settings: MpcSettings, xK, xf, S, con):
    n = settings.n
    inf = float('inf')
    if settings.terminal == 'hard':
        con(xK - xf, [0.0] * n, [0.0] * n, True)
        return 0
    if settings.terminal == 'l1':
        con(xK - xf - S, [-inf] * n, [0.0] * n, False)
        con(xK - xf + S, [0.0] * n, [inf] * n, False)
        return settings.terminal_weight * ca.sum1(S)
    return 0
