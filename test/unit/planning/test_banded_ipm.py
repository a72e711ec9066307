"""The banded interior-point kernel against a dense QP solver, and its convexification."""
import casadi as ca
import numpy as np

from flexarm_nodes.planning import banded_ipm


def _dense_from_lower_band(lb: np.ndarray) -> np.ndarray:
    u, N = lb.shape[0] - 1, lb.shape[1]
    M = np.zeros((N, N))
    for d in range(u + 1):
        for a in range(N - d):
            M[a + d, a] = M[a, a + d] = lb[d, a]
    return M


def test_ipm_matches_dense_qp():
    rng = np.random.default_rng(3)
    L, n = 7, 2
    N, u = L * n, 2 * n
    # SPD band matrix: blockdiag of stage blocks plus a second-difference coupling
    M = np.zeros((N, N))
    for i in range(L):
        A = rng.normal(size=(n, n))
        M[i * n:(i + 1) * n, i * n:(i + 1) * n] = A @ A.T + 0.5 * np.eye(n)
    D = np.zeros((L - 2, L))
    for k in range(L - 2):
        D[k, k:k + 3] = (1.0, -2.0, 1.0)
    M += np.kron(D.T @ D, np.eye(n))
    lb = np.zeros((u + 1, N))
    for d in range(u + 1):
        lb[d, :N - d] = np.diag(M, -d)
    np.testing.assert_allclose(_dense_from_lower_band(lb), M)
    g = rng.normal(size=(L, n)) * 5
    # rows: box on every stage, and a first-difference bound (two taps)
    idx, coef = [], []
    for i in range(L):
        for sign in (1.0, -1.0):
            idx.append([i, -1])
            coef.append([sign, 0.0])
    for i in range(L - 1):
        for sign in (1.0, -1.0):
            idx.append([i + 1, i])
            coef.append([sign, -sign])
    idx = np.array(idx, dtype=np.int64)
    coef = np.array(coef)
    m = idx.shape[0]
    h = rng.uniform(0.2, 1.0, size=(m, n))
    v, lam, s, it, status = banded_ipm.ipm(lb, g, h, np.zeros((L, n)), idx, coef, 1e-10, 60,
                                           1.0, np.zeros((0, 0)))
    assert status == 0
    # dense reference: per joint j the rows act on V[:, j]
    Gd = np.zeros((m * n, N))
    for r in range(m):
        for t in range(2):
            if idx[r, t] >= 0:
                for j in range(n):
                    Gd[r * n + j, idx[r, t] * n + j] = coef[r, t]
    qp = ca.conic('qp', 'qpoases', {'h': ca.Sparsity.dense(N, N), 'a': ca.Sparsity.dense(m * n, N)},
                  {'printLevel': 'none', 'print_time': False})
    ref = qp(h=M, g=g.reshape(-1), a=Gd, lba=-np.inf, uba=h.reshape(-1))
    np.testing.assert_allclose(v.reshape(-1), np.array(ref['x']).ravel(), atol=1e-6)
    assert np.all(Gd @ v.reshape(-1) <= h.reshape(-1) + 1e-8)
    assert np.all(lam >= 0) and np.all(s >= 0)


def test_assemble_takes_absolute_eigenvalues():
    n, stages, L = 3, 2, 3
    rng = np.random.default_rng(1)
    H = [rng.normal(size=(n, n)) for _ in range(stages)]
    H = [0.5 * (A + A.T) for A in H]
    grad = rng.normal(size=(stages, n))
    derivs = np.concatenate([grad.reshape(-1)] + [A.T.reshape(-1) for A in H])
    Y = rng.normal(size=(L, n))
    lbR = np.zeros((2 * n + 1, L * n))
    lb, g = banded_ipm.assemble(lbR, derivs, Y, np.zeros((L, n)), stages)
    for i, A in enumerate(H):
        w, V = np.linalg.eigh(A)
        absA = V @ np.diag(np.abs(w)) @ V.T
        for r in range(n):
            for c in range(r + 1):
                assert abs(lb[r - c, i * n + c] - absA[r, c]) < 1e-10
        np.testing.assert_allclose(g[i], grad[i] - absA @ Y[i], atol=1e-10)
    np.testing.assert_allclose(g[stages:], 0.0)
