"""Band assembly for joint-separable stage problems (used by :mod:`.sqp`).

Variables V ∈ ℝ^{L×n} are flattened stage-major, v[i·n + j] = V[i, j]. A matrix G (m × L)
shared by the n joint columns (rows coupling at most `band` + 1 neighbouring stages) gives
Gᵀ diag(d) G per joint; together with n × n blocks per stage the sum is a symmetric band
matrix of half width band·n, stored in LAPACK upper band form ab[u + a − b, b] = M[a, b].
"""
from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class BandedQp:
    """The fixed structure (G, band width) of a family of banded QPs.

    G: (m, L) constraint matrix shared by the n joint columns; band: half band width of M
    in stages (M couples stage i with stages i ± band at most; G's rows span ≤ band + 1
    stages).
    """

    def __init__(self, G: np.ndarray, n: int, band: int) -> None:
        G = np.asarray(G, float)
        self.m, self.L = G.shape
        self.n = n
        self.band = band
        self.G = sp.csr_matrix(G)
        self.GT = sp.csr_matrix(G.T)
        spread = max((int(np.ptp(np.flatnonzero(r))) if np.any(r) else 0) for r in G)
        if spread > band:
            raise ValueError(f'constraint rows span {spread} stages, band is {band}')
        # B maps the row weights d (m,) to the band entries of Gᵀ diag(d) G:
        #   (Gᵀ D G)[i, i + o] = Σ_r G[r, i] G[r, i + o] d_r,  o = 0..band
        blocks = [sp.csr_matrix((G[:, :self.L - o] * G[:, o:]).T) for o in range(band + 1)]
        self.B = sp.vstack(blocks).tocsr()
        self._splits = np.cumsum([self.L - o for o in range(band + 1)])[:-1]
        self.N = self.L * n
        self.u = band * n   # half band width in scalars

    # -------------------------------------------------------------- band helpers
    def zero_band(self) -> np.ndarray:
        return np.zeros((self.u + 1, self.N))

    def add_stage_band(self, ab: np.ndarray, vals: np.ndarray) -> None:
        """ab += the per-joint band Σ_o vals_o (entries (i, j) – (i + o, j)), vals from
        ``B @ d`` stacked (Σ_o (L − o), n)."""
        n = self.n
        for o, blk in enumerate(np.split(vals, self._splits)):
            ab[self.u - o * n, o * n:] += blk.reshape(-1)

    def add_block_diagonal(self, ab: np.ndarray, W: np.ndarray, first: int = 0) -> None:
        """ab += blockdiag(W_i) (n × n symmetric blocks at stages first..first+len(W)−1)."""
        n = self.n
        cnt = W.shape[0]
        for d in range(n):
            cols = np.arange(d, n)
            # entries (i, j2 − d) – (i, j2): column i·n + j2, band row u − d
            vals = W[:, cols - d, cols]                      # (cnt, n − d)
            idx = (np.arange(first, first + cnt)[:, None] * n + cols[None, :]).reshape(-1)
            ab[self.u - d, idx] += vals.reshape(-1)

    def band_matvec(self, ab: np.ndarray, v: np.ndarray) -> np.ndarray:
        """M v for M in upper band storage ab."""
        y = ab[self.u] * v
        for d in range(1, self.u + 1):
            diag = ab[self.u - d, d:]
            y[:-d] += diag * v[d:]
            y[d:] += diag * v[:-d]
        return y
