"""Physical consistency of inertial parameters (the pseudo-inertia LMI; ROS-free).

For link k with δ_k = [m, h, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz] (h = m c, I about the
joint frame's origin) the pseudo-inertia matrix is

    J_k = [[½ tr(I) 1₃ − I, h], [hᵀ, m]]   (4 × 4, the second moment of the mass density)

and δ_k belongs to some real mass distribution exactly when J_k ⪰ 0 (the density's second
moment is positive semidefinite). This implies m ≥ 0 and the inertia about the centre of
mass I − m S(c)ᵀ S(c) ⪰ 0 with the triangle inequalities, and is what [Liang2024]'s
feasibility set Ω (mass > 0, L_k − S(l_k)ᵀ S(l_k) / m_k ⪰ 0) asks, tightened to the triangle
inequalities. Rotor inertias and the eq. 3 friction coefficients must be ≥ 0.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def inertia_matrix(p: np.ndarray) -> np.ndarray:
    """The 3 × 3 I from [I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]."""
    xx, xy, yy, xz, yz, zz = p
    return np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])


def pseudo_inertia(link: np.ndarray) -> np.ndarray:
    """J_k of one link's 10 parameters (module docstring)."""
    link = np.asarray(link, dtype=float)
    m, h, inertia = link[0], link[1:4], inertia_matrix(link[4:10])
    J = np.zeros((4, 4))
    J[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = h
    J[3, 3] = m
    return J


@dataclass(frozen=True)
class Violation:
    """One physically impossible parameter: what (e.g. 'joint4: pseudo-inertia λ_min'),
    its value and the bound it breaks."""

    what: str
    value: float
    bound: str


def violations(delta: np.ndarray, names: tuple[str, ...], n: int, tol: float = 1e-9
               ) -> list[Violation]:
    """The physically impossible entries of a full vector δ (regressor.RigidRegressor
    order): masses < 0, pseudo-inertias with an eigenvalue < −tol, rotor inertias or
    friction coefficients < −tol."""
    out = []
    for k in range(n):
        link = delta[10 * k:10 * k + 10]
        joint = names[10 * k].split('.')[0]
        if link[0] < -tol:
            out.append(Violation(f'{joint}: mass', float(link[0]), '> 0 kg'))
        lam = float(np.linalg.eigvalsh(pseudo_inertia(link))[0])
        if lam < -tol:
            out.append(Violation(f'{joint}: pseudo-inertia λ_min', lam, '≥ 0 kg·m²'))
    for i in range(10 * n, delta.size):
        if delta[i] < -tol:
            out.append(Violation(names[i], float(delta[i]), '≥ 0'))
    return out
