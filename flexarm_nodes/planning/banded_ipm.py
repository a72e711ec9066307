"""Compiled kernel of the banded interior-point QP solver (numba; plain Python without it).

Problem (V ∈ ℝ^{L×n}, flattened stage-major v[i·n + j] = V[i, j]; one column per joint):

    min ½ vᵀ M v + gᵀ v   s.t.  Σ_t c[r, t] V[idx[r, t], j] ≤ h[r, j]   for all rows r, joints j

M is given in LAPACK *lower* band storage lb[d, a] = M[a + d, a], d = 0..u. The constraint
rows are short stencils (≤ T taps) shared by every joint column, so the Newton matrix
M + Gᵀ diag(λ/s) G keeps the band and is factorised by a banded Cholesky each iteration.
Mehrotra predictor–corrector (Nocedal & Wright, Alg. 16.4), fraction to the boundary 0.99.
"""
from __future__ import annotations

import math

import numpy as np

try:  # pragma: no cover - exercised when numba is installed
    from numba import njit
    HAVE_NUMBA = True
except ImportError:  # pragma: no cover
    HAVE_NUMBA = False

    def njit(*args, **kwargs):
        if args and callable(args[0]):
            return args[0]
        return lambda f: f

TAU = 0.99


@njit(cache=True)
def _band_matvec(lb, v, out):
    u, N = lb.shape[0] - 1, lb.shape[1]
    for a in range(N):
        out[a] = lb[0, a] * v[a]
    for d in range(1, u + 1):
        for a in range(N - d):
            m = lb[d, a]
            out[a + d] += m * v[a]
            out[a] += m * v[a + d]


@njit(cache=True)
def _gv(idx, coef, V, out):
    m, T = idx.shape
    n = V.shape[1]
    for r in range(m):
        for j in range(n):
            acc = 0.0
            for t in range(T):
                i = idx[r, t]
                if i >= 0:
                    acc += coef[r, t] * V[i, j]
            out[r, j] = acc


@njit(cache=True)
def _gtl(idx, coef, lam, out):
    m, T = idx.shape
    n = lam.shape[1]
    out[:, :] = 0.0
    for r in range(m):
        for t in range(T):
            i = idx[r, t]
            if i >= 0:
                c = coef[r, t]
                for j in range(n):
                    out[i, j] += c * lam[r, j]


@njit(cache=True)
def _chol_band(lb):
    """In-place banded Cholesky M = L Lᵀ (lower band storage). Returns False if not PD."""
    u, N = lb.shape[0] - 1, lb.shape[1]
    for j in range(N):
        s = lb[0, j]
        k0 = max(0, j - u)
        for k in range(k0, j):
            x = lb[j - k, k]
            s -= x * x
        if s <= 0.0 or not math.isfinite(s):
            return False
        djj = math.sqrt(s)
        lb[0, j] = djj
        for i in range(j + 1, min(N, j + u + 1)):
            s = lb[i - j, j]
            k0 = max(0, i - u)
            for k in range(k0, j):
                s -= lb[i - k, k] * lb[j - k, k]
            lb[i - j, j] = s / djj
    return True


@njit(cache=True)
def _chol_solve(lb, b):
    u, N = lb.shape[0] - 1, lb.shape[1]
    for a in range(N):                       # L y = b
        s = b[a]
        for k in range(max(0, a - u), a):
            s -= lb[a - k, k] * b[k]
        b[a] = s / lb[0, a]
    for a in range(N - 1, -1, -1):           # Lᵀ x = y
        s = b[a]
        for k in range(a + 1, min(N, a + u + 1)):
            s -= lb[k - a, a] * b[k]
        b[a] = s / lb[0, a]


@njit(cache=True)
def _max_step(x, dx):
    a = 1.0 / TAU
    for r in range(x.shape[0]):
        for j in range(x.shape[1]):
            if dx[r, j] < 0.0:
                t = -x[r, j] / dx[r, j]
                if t < a:
                    a = t
    return a


@njit(cache=True)
def _direction(lbf, idx, coef, r_d, r_p, r_c, s, lam, dv, ds, dl, tmp_m, tmp_l):
    # (M + Gᵀ Λ S⁻¹ G) Δv = −r_d − Gᵀ (r_c + λ∘r_p)/s
    L, n = r_d.shape
    tmp_m[:, :] = (r_c + lam * r_p) / s
    _gtl(idx, coef, tmp_m, tmp_l)
    rhs = (-r_d - tmp_l).reshape(L * n)
    _chol_solve(lbf, rhs)
    dv[:, :] = rhs.reshape(L, n)
    _gv(idx, coef, dv, ds)
    ds[:, :] = -r_p - ds
    dl[:, :] = (r_c - lam * ds) / s


@njit(cache=True)
def _newton_matrix(lb0, lbf, idx, coef, lam, s, n):
    """lbf = M + Gᵀ diag(λ/s) G in lower band storage."""
    m, T = idx.shape
    lbf[:, :] = lb0
    for r in range(m):
        for t1 in range(T):
            i1 = idx[r, t1]
            if i1 < 0:
                continue
            for t2 in range(T):
                i2 = idx[r, t2]
                if i2 < i1:
                    continue
                cc = coef[r, t1] * coef[r, t2]
                dd = (i2 - i1) * n
                for j in range(n):
                    lbf[dd, i1 * n + j] += cc * lam[r, j] / s[r, j]


@njit(cache=True)
def ipm(lb0, g, h, v0, idx, coef, tol, max_iter, mu0, lam0):
    """Solve the QP of the module docstring from the primal guess v0 (L, n) and, when
    lam0 has the shape of h, the multiplier guess lam0 (warm start: s = max(h − G v0, √mu0),
    λ = max(lam0, √mu0)); otherwise a centred start (Nocedal & Wright §16.6).

    Returns (v, lam, s, iterations, status) with status 0 converged, 1 iteration limit,
    2 factorisation failure.
    """
    L, n = v0.shape
    m = h.shape[0]
    N = L * n
    v = v0.copy()
    s = np.empty((m, n))
    _gv(idx, coef, v, s)
    s = h - s
    delta = math.sqrt(mu0)
    lam = np.empty((m, n))
    for r in range(m):
        for j in range(n):
            if s[r, j] < delta:
                s[r, j] = delta
            lam[r, j] = mu0 / s[r, j]
    gmax = 0.0
    for i in range(L):
        for j in range(n):
            gmax = max(gmax, abs(g[i, j]))
    scale = 1.0 + gmax
    r_d = np.empty((L, n))
    r_p = np.empty((m, n))
    tmp_l = np.empty((L, n))
    tmp_m = np.empty((m, n))
    Mv = np.empty(N)
    dv = np.empty((L, n))
    ds = np.empty((m, n))
    dl = np.empty((m, n))
    lbf = np.empty_like(lb0)
    status = 1
    it = 0
    # initial point (Nocedal & Wright §16.6): one affine-scaling step from (v0, s, λ), then
    # s, λ ← max(floor, |· + Δ·|), floor = sqrt(mu0)
    warm = lam0.shape[0] == m and lam0.shape[1] == n
    if warm:
        lam = np.maximum(lam0, delta)
    _band_matvec(lb0, v.reshape(N), Mv)
    _gtl(idx, coef, lam, tmp_l)
    r_d[:, :] = Mv.reshape(L, n) + g + tmp_l
    _gv(idx, coef, v, r_p)
    r_p[:, :] = r_p + s - h
    _newton_matrix(lb0, lbf, idx, coef, lam, s, n)
    if not warm and _chol_band(lbf):
        r_c = -s * lam
        _direction(lbf, idx, coef, r_d, r_p, r_c, s, lam, dv, ds, dl, tmp_m, tmp_l)
        s = np.maximum(delta, np.abs(s + ds))
        lam = np.maximum(delta, np.abs(lam + dl))
    while it < max_iter:
        _band_matvec(lb0, v.reshape(N), Mv)
        _gtl(idx, coef, lam, tmp_l)
        r_d[:, :] = Mv.reshape(L, n) + g + tmp_l
        _gv(idx, coef, v, r_p)
        r_p[:, :] = r_p + s - h
        mu = np.sum(s * lam) / (m * n)
        if np.max(np.abs(r_d)) <= tol * scale and np.max(np.abs(r_p)) <= tol and mu <= tol:
            status = 0
            break
        it += 1
        _newton_matrix(lb0, lbf, idx, coef, lam, s, n)
        if not _chol_band(lbf):
            status = 2
            break
        r_c = -s * lam
        _direction(lbf, idx, coef, r_d, r_p, r_c, s, lam, dv, ds, dl, tmp_m, tmp_l)
        a_aff = min(_max_step(s, ds), _max_step(lam, dl))
        mu_aff = np.sum((s + a_aff * ds) * (lam + a_aff * dl)) / (m * n)
        sigma = (mu_aff / mu) ** 3 if mu > 0 else 0.0
        r_c = -s * lam - ds * dl + sigma * mu
        _direction(lbf, idx, coef, r_d, r_p, r_c, s, lam, dv, ds, dl, tmp_m, tmp_l)
        alpha = min(1.0, TAU * _max_step(s, ds), TAU * _max_step(lam, dl))
        v += alpha * dv
        s += alpha * ds
        lam += alpha * dl
    return v, lam, s, it, status


@njit(cache=True)
def _jacobi_abs(A, out):
    """out = V |Λ| Vᵀ for the symmetric A = V Λ Vᵀ (cyclic Jacobi; A is overwritten)."""
    n = A.shape[0]
    V = np.eye(n)
    for _sweep in range(30):
        off = 0.0
        for p in range(n):
            for q in range(p + 1, n):
                off += A[p, q] * A[p, q]
        if off < 1e-30:
            break
        for p in range(n):
            for q in range(p + 1, n):
                apq = A[p, q]
                if abs(apq) < 1e-300:
                    continue
                theta = (A[q, q] - A[p, p]) / (2.0 * apq)
                t = (1.0 if theta >= 0 else -1.0) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                sn = t * c
                for k in range(n):           # A ← Jᵀ A J
                    akp, akq = A[k, p], A[k, q]
                    A[k, p] = c * akp - sn * akq
                    A[k, q] = sn * akp + c * akq
                for k in range(n):
                    apk, aqk = A[p, k], A[q, k]
                    A[p, k] = c * apk - sn * aqk
                    A[q, k] = sn * apk + c * aqk
                for k in range(n):
                    vkp, vkq = V[k, p], V[k, q]
                    V[k, p] = c * vkp - sn * vkq
                    V[k, q] = sn * vkp + c * vkq
    for r in range(n):
        for c2 in range(n):
            acc = 0.0
            for k in range(n):
                acc += V[r, k] * abs(A[k, k]) * V[c2, k]
            out[r, c2] = acc


@njit(cache=True)
def assemble(lbR, derivs, Y, gbase, stages):
    """The QP of one SQP iteration: lb = lbR + blockdiag(|∇²c(x_i)|), g = gbase + ∇c(x_i)
    − |∇²c(x_i)| x_i for the stages i < `stages` (x_i = Y[i]); `derivs` holds the stage
    gradients (stages·n) then the stage Hessians (stages·n·n, column-major per stage)."""
    n = Y.shape[1]
    lb = lbR.copy()
    g = gbase.copy()
    A = np.empty((n, n))
    W = np.empty((n, n))
    off = stages * n
    for i in range(stages):
        for c in range(n):
            for r in range(n):
                A[r, c] = 0.5 * (derivs[off + (i * n + c) * n + r]
                                 + derivs[off + (i * n + r) * n + c])
        _jacobi_abs(A, W)
        for r in range(n):
            acc = derivs[i * n + r]
            for c in range(n):
                acc -= W[r, c] * Y[i, c]
                if r >= c:
                    lb[r - c, i * n + c] += W[r, c]
            g[i, r] += acc
    return lb, g


def compile_all() -> None:
    """Compile (or load from numba's disk cache) the kernel on a tiny problem."""
    n, L = 1, 3
    lb = np.zeros((3, L))
    lb[0] = 1.0
    idx = np.array([[0, -1], [1, 2]], dtype=np.int64)
    coef = np.array([[1.0, 0.0], [1.0, -1.0]])
    h = np.ones((2, n))
    ipm(lb, np.zeros((L, n)), h, np.zeros((L, n)), idx, coef, 1e-8, 20, 1.0, np.zeros((0, 0)))
    ipm(lb, np.zeros((L, n)), h, np.zeros((L, n)), idx, coef, 1e-8, 20, 1e-6, np.ones((2, n)))
    assemble(lb, np.zeros(2 * n + 2 * n * n), np.zeros((L, n)), np.zeros((L, n)), 2)


if __name__ == '__main__':
    compile_all()
