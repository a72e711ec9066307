"""Chebyshev–Gauss–Lobatto (CGL) collocation pieces: nodes, the differentiation matrix and
barycentric interpolation ([Liang2024] §3.1 eqs. 14–15 and §3.3 eqs. 19–20; Berrut and
Trefethen, "Barycentric Lagrange interpolation", SIAM Review 2004). ROS-free, numpy only.

Nodes on s ∈ [−1, 1], in increasing order, and their times over a move of duration t_f:

    s_k = −cos(k π / N),   T_k = t_f (s_k + 1) / 2,   k = 0 … N

(the paper numbers them from the other end; T_0 = 0 and T_N = t_f either way).

Barycentric weights of the CGL nodes (closed form): w_k = (−1)^k δ_k with δ_0 = δ_N = ½ and
δ_k = 1 otherwise. The interpolating polynomial of values f_k (second barycentric form) is

    p(s) = Σ_k w_k f_k / (s − s_k)  /  Σ_k w_k / (s − s_k),     p(s_k) = f_k,

and its derivative at the nodes is D f with the differentiation matrix

    D_ij = (w_j / w_i) / (s_i − s_j)  (i ≠ j),     D_ii = −Σ_{j≠i} D_ij,

exact for every polynomial of degree ≤ N. In time, d/dt = (2 / t_f) d/ds (eq. 15).
"""
from __future__ import annotations

import numpy as np


def _check_n(n: int) -> int:
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or not 2 <= n <= 200:
        raise ValueError(f'N = {n!r}: expected an integer number of intervals in [2, 200]')
    return int(n)


def cgl_nodes(n: int) -> np.ndarray:
    """The N + 1 CGL nodes s_k = −cos(kπ/N) on [−1, 1], increasing (ValueError for N
    outside [2, 200])."""
    n = _check_n(n)
    s = -np.cos(np.pi * np.arange(n + 1) / n)
    s[0], s[-1] = -1.0, 1.0
    if n % 2 == 0:
        s[n // 2] = 0.0
    return s


def cgl_times(n: int, duration: float) -> np.ndarray:
    """T_k = t_f (s_k + 1) / 2 [s]: the CGL nodes over a move of `duration` s."""
    return 0.5 * float(duration) * (cgl_nodes(n) + 1.0)


def cgl_weights(n: int) -> np.ndarray:
    """Barycentric weights w_k = (−1)^k δ_k of the CGL nodes (module docstring)."""
    n = _check_n(n)
    w = np.where(np.arange(n + 1) % 2 == 0, 1.0, -1.0)
    w[0] *= 0.5
    w[-1] *= 0.5
    return w


def differentiation_matrix(n: int) -> np.ndarray:
    """(N + 1) × (N + 1) matrix D with (D f)_i = p'(s_i) for the interpolant p of f on the
    CGL nodes (module docstring; diagonal by the negative-sum rule)."""
    s, w = cgl_nodes(n), cgl_weights(n)
    diff = s[:, None] - s[None, :]
    np.fill_diagonal(diff, 1.0)
    D = (w[None, :] / w[:, None]) / diff
    np.fill_diagonal(D, 0.0)
    np.fill_diagonal(D, -D.sum(axis=1))
    return D


def barycentric(s_nodes: np.ndarray, weights: np.ndarray, values: np.ndarray,
                s: np.ndarray) -> np.ndarray:
    """The interpolant of `values` (N + 1, …) at the nodes evaluated at `s` (second
    barycentric form, eq. 19–20); exact at the nodes. Returns shape (len(s), …)."""
    s = np.asarray(s, dtype=float).reshape(-1)
    f = np.asarray(values, dtype=float)
    diff = s[:, None] - np.asarray(s_nodes, dtype=float)[None, :]
    exact = diff == 0.0
    diff[exact] = 1.0
    c = np.asarray(weights, dtype=float)[None, :] / diff
    flat = f.reshape(f.shape[0], -1)
    out = (c @ flat) / c.sum(axis=1, keepdims=True)
    rows, cols = np.nonzero(exact)
    out[rows] = flat[cols]
    return out.reshape((s.size,) + f.shape[1:])


def interpolate_in_time(values: np.ndarray, duration: float, t: np.ndarray) -> np.ndarray:
    """The CGL interpolant of node `values` (N + 1, …) over [0, duration] at times `t` [s]."""
    n = np.asarray(values).shape[0] - 1
    return barycentric(cgl_nodes(n), cgl_weights(n), values,
                       2.0 * np.asarray(t, dtype=float) / float(duration) - 1.0)
