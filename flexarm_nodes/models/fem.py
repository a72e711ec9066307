"""Euler–Bernoulli finite elements of a hub-driven link (ROS-free; [DelayKF] §2.1).

The link is clamped to a rigid hub of radius r that rotates by θ about the vertical axis. A
point at distance x from the clamp moves transversally by y = (r + x) θ + w(x) (small
motion, rotating frame). Each element of length l carries cubic Hermite shape functions
N(ξ) for the nodal deflection and slope [w_a, w'_a, w_b, w'_b]; node 0 is the clamp, so
the elastic coordinates are [w_1, w'_1, …, w_ne, w'_ne] (2·ne DOF). With z = [θ; q]:

    T = ½ ż^T M ż,  M_θθ = J_hub + Σ∫ρA (r+x)² dx + m_p (r+L)² + J_p,
                    M_θq = Σ∫ρA (r+x) N dx + tip terms,   M_qq = Σ∫ρA NᵀN dx + tip terms
    V = ½ qᵀ K q,   K_qq = Σ∫EI N''ᵀN'' dx

(the accelerometer at the tip is a payload of mass m_p and rotary inertia J_p). Integrals
use 4-point Gauss–Legendre quadrature (exact for these polynomials).
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

_GX, _GW = np.polynomial.legendre.leggauss(4)
_XI = 0.5 * (_GX + 1.0)
_WI = 0.5 * _GW


def hermite(xi: np.ndarray, length: float, deriv: int = 0) -> np.ndarray:
    """Cubic Hermite shape functions (rows: points, cols: [w_a, w'_a, w_b, w'_b]) and their
    x-derivatives (deriv 0, 1, 2) at local coordinate ξ = x/l ∈ [0, 1]."""
    xi = np.atleast_1d(np.asarray(xi, dtype=float))
    lgt = length
    if deriv == 0:
        cols = [1 - 3 * xi**2 + 2 * xi**3, lgt * (xi - 2 * xi**2 + xi**3),
                3 * xi**2 - 2 * xi**3, lgt * (-xi**2 + xi**3)]
    elif deriv == 1:
        cols = [(-6 * xi + 6 * xi**2) / lgt, 1 - 4 * xi + 3 * xi**2,
                (6 * xi - 6 * xi**2) / lgt, -2 * xi + 3 * xi**2]
    elif deriv == 2:
        cols = [(-6 + 12 * xi) / lgt**2, (-4 + 6 * xi) / lgt,
                (6 - 12 * xi) / lgt**2, (-2 + 6 * xi) / lgt]
    else:
        raise ValueError(f'hermite: deriv = {deriv}: must be 0, 1 or 2')
    return np.stack(cols, axis=-1)


@dataclass(frozen=True)
class Section:
    """One run of equal elements: n elements over `length` [m] with EI [N·m²], ρA [kg/m]."""

    n_elements: int
    length: float
    ei: float
    rho_a: float


@dataclass(frozen=True)
class BeamMesh:
    """Nodes and per-element properties of a link assembled from sections."""

    x: np.ndarray        # (ne+1,) node positions from the clamp [m]
    ei: np.ndarray       # (ne,)
    rho_a: np.ndarray    # (ne,)

    @property
    def n_elements(self) -> int:
        return len(self.ei)

    @property
    def length(self) -> float:
        return float(self.x[-1])

    @property
    def n_dof(self) -> int:
        return 2 * self.n_elements

    def element_of(self, x: float) -> tuple[int, float]:
        """Element index and local ξ of a point x on the link."""
        e = int(np.clip(np.searchsorted(self.x, x, side='right') - 1, 0, self.n_elements - 1))
        le = self.x[e + 1] - self.x[e]
        return e, float((x - self.x[e]) / le)

    def dofs(self, e: int) -> list[int]:
        """Indices (in q) of element e's [w_a, w'_a, w_b, w'_b]; −1 for the clamped node."""
        a = 2 * (e - 1)
        return [a, a + 1, a + 2, a + 3] if e > 0 else [-1, -1, 0, 1]

    def interpolation(self, x: float, deriv: int = 0) -> np.ndarray:
        """Row vector c with w^(deriv)(x) = c · q."""
        e, xi = self.element_of(x)
        le = self.x[e + 1] - self.x[e]
        n = hermite(np.array([xi]), le, deriv)[0]
        row = np.zeros(self.n_dof)
        for k, d in enumerate(self.dofs(e)):
            if d >= 0:
                row[d] += n[k]
        return row


def mesh(sections: Sequence[Section]) -> BeamMesh:
    """Concatenate sections (clamp first) into a mesh."""
    xs, ei, ra = [0.0], [], []
    for s in sections:
        le = s.length / s.n_elements
        for _ in range(s.n_elements):
            xs.append(xs[-1] + le)
            ei.append(s.ei)
            ra.append(s.rho_a)
    return BeamMesh(np.array(xs), np.array(ei), np.array(ra))


def assemble(m: BeamMesh, hub_inertia: float = 0.0, hub_radius: float = 0.0,
             tip_mass: float = 0.0, tip_inertia: float = 0.0
             ) -> tuple[np.ndarray, np.ndarray]:
    """Mass and stiffness matrices over z = [θ; q] (size 1 + 2·ne), module docstring."""
    n = 1 + m.n_dof
    M = np.zeros((n, n))
    K = np.zeros((n, n))
    for e in range(m.n_elements):
        le = m.x[e + 1] - m.x[e]
        N = hermite(_XI, le, 0)
        B = hermite(_XI, le, 2)
        xg = m.x[e] + le * _XI + hub_radius
        w = _WI * le
        me = m.rho_a[e] * (N.T * w) @ N
        ke = m.ei[e] * (B.T * w) @ B
        mt = m.rho_a[e] * (N.T @ (w * xg))
        idx = [d + 1 if d >= 0 else -1 for d in m.dofs(e)]
        M[0, 0] += m.rho_a[e] * float(np.sum(w * xg**2))
        for a, ia in enumerate(idx):
            if ia < 0:
                continue
            M[0, ia] += mt[a]
            M[ia, 0] += mt[a]
            for b, ib in enumerate(idx):
                if ib < 0:
                    continue
                M[ia, ib] += me[a, b]
                K[ia, ib] += ke[a, b]
    # hub, tip payload: y_tip = (r+L) θ + w_L, slope θ + w'_L
    r_tip = hub_radius + m.length
    iw, ir = n - 2, n - 1
    M[0, 0] += hub_inertia + tip_mass * r_tip**2 + tip_inertia
    M[0, iw] += tip_mass * r_tip
    M[iw, 0] += tip_mass * r_tip
    M[0, ir] += tip_inertia
    M[ir, 0] += tip_inertia
    M[iw, iw] += tip_mass
    M[ir, ir] += tip_inertia
    return M, K
