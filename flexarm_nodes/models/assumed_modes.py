"""Assumed-mode model of a hub-driven flexible link with a collocated PZT pair ([OptPZT] §2).

Deflection w(x, t) = Σ_i ψ_i(x) a_i(t) on a Rayleigh–Ritz basis built from the n_basis
clamped-free modes φ_i of the uniform strip carrying the tip mass and tip rotary inertia
(:mod:`flexarm_nodes.models.beam`; exact for a uniform strip — a plain clamped-free basis
has φ''(L) = 0 and converges slowly when a tip inertia makes the tip moment non-zero).
Where bonded patches stiffen the strip, the curvature of the true modes jumps at the patch
ends (the moment is continuous, EI is not), which smooth functions capture slowly; the basis
is therefore stiffness-weighted: ψ_i'' = φ_i'' EI₀/EI(x) with ψ_i(0) = ψ_i'(0) = 0 (closed
form in :class:`Basis`; ψ_i = φ_i without patch structure). A point at distance x from
the clamp moves transversally by y = (r + x) θ + w (hub radius r, horizontal plane, no
gravity in the plane). Hamilton's principle ([OptPZT] appendix, linear terms) gives

    T = ½ J_eff θ̇² + ½ ∫₀ᴸ m(x) ((r+x) θ̇ + ẇ)² dx + ½ m_t ((r+L) θ̇ + ẇ_L)² + ½ J_t (θ̇ + ẇ'_L)²
    V = ½ ∫₀ᴸ EI(x) w''² dx,   δW = τ δθ + M_p (δw'(x₂) − δw'(x₁))

with J_eff = J_hub + N² J_rotor (gear ratio N), m(x), EI(x) the strip's values plus — where
the patches are bonded and `structure` is on — the two PZT layers (mass 2 ρ_p b_p t_p,
stiffness 2 E_p b_p ((t/2 + t_p)³ − (t/2)³)/3). The PZT pair driven antisymmetrically by V
bends the strip with the moment M_p = E_p d31 b_p (t + t_p) V (uniform-strain model of a
symmetric bimorph), acting as a pair of end moments at the patch ends x₁, x₂.

The clamped Ritz problem K_a v = ω² M_a v is solved once; its n_modes lowest mass-normalised
eigenvectors become the modal coordinates η (ψ_k = Σ_i φ_i v_ik), so z = [θ; η] with

    M = [[J_θθ, m_θηᵀ], [m_θη, I]],  K = diag(0, ω_k²),  D = diag(c_joint, 2 ζ ω_k)

(modal damping ratio ζ). Strain at a gauge on the strip surface: ε = (t/2) w''(x_g) [µε].
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from flexarm_nodes.models import beam


@dataclass(frozen=True)
class PztPair:
    """A collocated PZT pair bonded on both faces from `start` over `length` [m]."""

    name: str
    start: float
    length: float
    width: float
    thickness: float
    modulus: float
    density: float
    d31: float
    voltage_limit: float
    structure: bool = True

    def moment_per_volt(self, strip_thickness: float) -> float:
        """M_p / V = E_p d31 b_p (t + t_p) [N·m/V]."""
        return self.modulus * self.d31 * self.width * (strip_thickness + self.thickness)

    def added_rho_a(self) -> float:
        return 2.0 * self.density * self.width * self.thickness if self.structure else 0.0

    def added_ei(self, strip_thickness: float) -> float:
        if not self.structure:
            return 0.0
        h = 0.5 * strip_thickness
        return 2.0 * self.modulus * self.width * ((h + self.thickness) ** 3 - h ** 3) / 3.0


@dataclass(frozen=True)
class AssumedModeLink:
    """Parameters of the hub + strip (SI units; see module docstring)."""

    length: float
    width: float
    thickness: float
    modulus: float
    density: float
    damping_ratio: float
    n_basis: int
    n_modes: int
    hub_inertia: float = 0.0
    hub_radius: float = 0.0
    gear_ratio: float = 1.0
    rotor_inertia: float = 0.0
    joint_damping: float = 0.0
    tip_mass: float = 0.0
    tip_inertia: float = 0.0
    pzts: tuple[PztPair, ...] = field(default_factory=tuple)

    @property
    def ei(self) -> float:
        return self.modulus * self.width * self.thickness ** 3 / 12.0

    @property
    def rho_a(self) -> float:
        return self.density * self.width * self.thickness


@dataclass(frozen=True)
class Basis:
    """Stiffness-weighted clamped-free basis ψ_i (module docstring): ψ_i'' = φ_i'' EI₀/EI(x),
    ψ_i(0) = ψ_i'(0) = 0. Over a patch [x₁, x₂] with ratio k = EI₀/EI_p, c = 1 − k:

        ψ = φ − c g,  g = 0 (x < x₁);  φ(x) − φ(x₁) − φ'(x₁)(x − x₁) (x₁ ≤ x ≤ x₂);
                          φ(x₂) − φ(x₁) − φ'(x₁)(x₂ − x₁) + (φ'(x₂) − φ'(x₁))(x − x₂) (x > x₂)
    """

    length: float
    lam: np.ndarray
    mu: float
    patches: tuple[tuple[float, float, float], ...]   # (x1, x2, c)

    def phi(self, x: np.ndarray, deriv: int) -> np.ndarray:
        return np.stack([beam.mode_shape(x, self.length, lk, deriv, self.mu)
                         for lk in self.lam], axis=-1)

    def __call__(self, x: np.ndarray | float, deriv: int = 0) -> np.ndarray:
        """ψ_i^(deriv)(x), shape (len(x), n_basis); deriv 0..2."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        out = self.phi(x, deriv)
        for x1, x2, c in self.patches:
            if c == 0.0:
                continue
            inside = ((x >= x1) & (x <= x2))[:, None]
            beyond = (x > x2)[:, None]
            e = np.array([x1, x2])
            p0, p1 = self.phi(e, 0), self.phi(e, 1)
            if deriv == 0:
                g = np.where(inside, out - p0[0] - p1[0] * (x - x1)[:, None], 0.0)
                g = g + np.where(beyond, p0[1] - p0[0] - p1[0] * (x2 - x1)
                                 + (p1[1] - p1[0]) * (x - x2)[:, None], 0.0)
            elif deriv == 1:
                g = np.where(inside, out - p1[0], 0.0) + np.where(beyond, p1[1] - p1[0], 0.0)
            else:
                g = np.where(inside, out, 0.0)
            out = out - c * g
        return out


@dataclass(frozen=True)
class ModalModel:
    """Result of :func:`assemble`: matrices over z = [θ; η] and the mode shapes."""

    link: AssumedModeLink
    M: np.ndarray
    D: np.ndarray
    K: np.ndarray
    omega: np.ndarray          # clamped modal frequencies [rad/s] of the retained modes
    basis: Basis
    V: np.ndarray              # (n_basis, n_modes) Ritz vectors

    def shape(self, x: np.ndarray | float, deriv: int = 0) -> np.ndarray:
        """Retained mode shapes w_k^(deriv)(x) = Σ_i ψ_i^(deriv)(x) v_ik, (len(x), n_modes)."""
        return self.basis(x, deriv) @ self.V

    def pzt_input(self, p: PztPair) -> np.ndarray:
        """Generalised force on z per volt: [0; M_p/V (w_k'(x₂) − w_k'(x₁))]."""
        d = self.shape([p.start, p.start + p.length], 1)
        return np.concatenate([[0.0], p.moment_per_volt(self.link.thickness) * (d[1] - d[0])])


def _quadrature(breaks: Sequence[float], n: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss–Legendre points/weights with n points on each interval between breaks."""
    xg, wg = np.polynomial.legendre.leggauss(n)
    xs, ws = [], []
    for a, b in zip(breaks[:-1], breaks[1:]):
        if b > a:
            xs.append(0.5 * (b - a) * (xg + 1.0) + a)
            ws.append(0.5 * (b - a) * wg)
    return np.concatenate(xs), np.concatenate(ws)


def assemble(link: AssumedModeLink) -> ModalModel:
    """Rayleigh–Ritz assembly and modal truncation (module docstring)."""
    L, r = link.length, link.hub_radius
    mu = link.tip_mass / (link.rho_a * L)
    jt = link.tip_inertia / (link.rho_a * L ** 3)
    lam = beam.eigenvalues(link.n_basis, mu, jt)
    nb = link.n_basis
    ei0 = link.ei
    patches = tuple((p.start, p.start + p.length,
                     1.0 - ei0 / (ei0 + p.added_ei(link.thickness))) for p in link.pzts)
    basis = Basis(L, lam, mu, patches)
    breaks = sorted({0.0, L, *(x for p in patches for x in p[:2])})
    xq, wq = _quadrature(breaks, max(60, 4 * nb))
    rho_a = np.full_like(xq, link.rho_a)
    ei = np.full_like(xq, ei0)
    for p in link.pzts:
        on = (xq >= p.start) & (xq <= p.start + p.length)
        rho_a[on] += p.added_rho_a()
        ei[on] += p.added_ei(link.thickness)
    psi = basis(xq, 0)
    dd = basis(xq, 2)
    Ma = (psi.T * (wq * rho_a)) @ psi
    Ka = (dd.T * (wq * ei)) @ dd
    m_th = psi.T @ (wq * rho_a * (r + xq))
    J_th = (link.hub_inertia + link.gear_ratio ** 2 * link.rotor_inertia
            + float(np.sum(wq * rho_a * (r + xq) ** 2)))
    tip = basis(L, 0)[0]
    tip_d = basis(L, 1)[0]
    Ma += link.tip_mass * np.outer(tip, tip) + link.tip_inertia * np.outer(tip_d, tip_d)
    m_th += link.tip_mass * (r + L) * tip + link.tip_inertia * tip_d
    J_th += link.tip_mass * (r + L) ** 2 + link.tip_inertia
    w2, V = scipy.linalg.eigh(0.5 * (Ka + Ka.T), 0.5 * (Ma + Ma.T))
    nm = link.n_modes
    V = V[:, :nm]
    # sign: positive root curvature for each retained mode
    root_dd = basis(0.0, 2)[0] @ V
    V = V * np.where(root_dd < 0, -1.0, 1.0)
    omega = np.sqrt(w2[:nm])
    n = 1 + nm
    M = np.zeros((n, n))
    M[0, 0] = J_th
    M[0, 1:] = M[1:, 0] = V.T @ m_th
    M[1:, 1:] = np.eye(nm)            # mass-normalised Ritz vectors
    K = np.zeros((n, n))
    K[1:, 1:] = np.diag(omega ** 2)
    D = np.zeros((n, n))
    D[0, 0] = link.joint_damping
    D[1:, 1:] = np.diag(2.0 * link.damping_ratio * omega)
    return ModalModel(link, M, D, K, omega, basis, V)


def strain_rows(model: ModalModel, positions: Sequence[float]) -> np.ndarray:
    """C_strain over z: ε = (t/2) w''(x_g) · 1e6 [µε per unit η]."""
    t = model.link.thickness
    rows = np.zeros((len(positions), model.M.shape[0]))
    if len(positions):
        rows[:, 1:] = 0.5 * t * 1e6 * model.shape(list(positions), 2)
    return rows
