"""Continuum reference frequencies for finite-segment arms: each elastic link as an
Euler–Bernoulli cantilever clamped at its joint and carrying, at its tip, everything downstream
as one rigid body (joints clamped, straight configuration q = 0, no gravity).

The tip body enters through its 2×2 mass matrix in the bending plane, taken about the tip
point: m (mass), s = m d (first moment, d = offset of its centre of mass along the link
axis), J (rotary inertia about the tip, about the bending axis). With w(x) = A(cos βx − cosh βx)
+ B(sin βx − sinh βx) the free-end conditions become

    EI w''(L)  =  ω² (s w(L) + J w'(L)),       EI w'''(L) = −ω² (m w(L) + s w'(L)),

and with λ = βL, μ = m/(ρA L), σ = s/(ρA L²), j = J/(ρA L³), basis φ₁ = cos − cosh,
φ₂ = sin − sinh (derivatives in λ), the characteristic equation is det R(λ) = 0 with

    R = [[φᵢ'' − λ²σ φᵢ − λ³ j φᵢ'], [φᵢ''' + λ μ φᵢ + λ²σ φᵢ']],  i = 1, 2,

ω = λ² √(EI/(ρA L⁴)). For s = 0 it reduces to the equation in models/beam.py. This is exact
for the continuum when the downstream arm is rigid in that plane (tudora3: the forearm bends
only in the orthogonal plane) — the finite-segment model converges to it as O(1/n²).
"""
from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
from scipy.optimize import brentq

from flexarm_nodes.errors import ModelError


def _rows(lam: float, mu: float, sigma: float, j: float) -> float:
    """det R(λ), every φ divided by cosh λ (finite for large λ)."""
    c, s = math.cos(lam), math.sin(lam)
    ich = 1.0 / math.cosh(lam) if lam < 700 else 0.0
    th = math.tanh(lam)
    c_, s_ = c * ich, s * ich
    # φ, φ', φ'', φ''' of φ1 = cos − cosh and φ2 = sin − sinh, over cosh λ
    p1 = (c_ - 1.0, -s_ - th, -c_ - 1.0, s_ - th)
    p2 = (s_ - th, c_ - 1.0, -s_ - th, -c_ - 1.0)

    def r(p):
        return (p[2] - lam ** 2 * sigma * p[0] - lam ** 3 * j * p[1],
                p[3] + lam * mu * p[0] + lam ** 2 * sigma * p[1])

    a, b = r(p1), r(p2)
    return a[0] * b[1] - a[1] * b[0]


def tip_body_eigenvalues(n: int, mu: float, sigma: float, j: float) -> np.ndarray:
    """First n roots λ of det R(λ) = 0 (module docstring)."""
    if n < 1:
        raise ModelError(f'tip_body_eigenvalues: n = {n}: must be >= 1')
    roots: list[float] = []
    step, a = 0.01, 1e-4
    fa = _rows(a, mu, sigma, j)
    while len(roots) < n:
        b = a + step
        fb = _rows(b, mu, sigma, j)
        if fa * fb < 0:
            roots.append(brentq(_rows, a, b, args=(mu, sigma, j), xtol=1e-14, rtol=1e-15))
        a, fa = b, fb
        if a > 10.0 * (n + 2) * math.pi:
            raise ModelError(f'tip_body_eigenvalues: found only {len(roots)} of {n} roots')
    return np.array(roots)


def tip_body_frequencies(n: int, length: float, ei: float, rho_a: float, mass: float,
                         first_moment: float, inertia: float) -> np.ndarray:
    """First n clamped natural frequencies [Hz] of a uniform beam with a rigid tip body
    (mass [kg], first moment m·d [kg·m], inertia about the tip [kg·m²])."""
    lam = tip_body_eigenvalues(n, mass / (rho_a * length), first_moment / (rho_a * length ** 2),
                               inertia / (rho_a * length ** 3))
    return lam ** 2 * math.sqrt(ei / (rho_a * length ** 4)) / (2.0 * math.pi)


def downstream_tip_body(model: pin.Model, last_joint: int, tip_place: pin.SE3,
                        tip_body: pin.Inertia, bending_axis: np.ndarray
                        ) -> tuple[float, float, float]:
    """(m, s, J) of everything an elastic link carries at its tip, all joints at 0: its `tip`
    body (given in the tip frame) plus every body in the subtree below its last segment
    joint, in the bending plane: u_w = [(b × x̂); 0], u_θ = [0; b] against the 6×6 spatial
    inertia about the tip (pinocchio [linear; angular] order)."""
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    oMtip = data.oMi[last_joint] * tip_place
    total = pin.Inertia(tip_body)
    for jid in model.subtrees[last_joint]:
        if jid != last_joint:
            total += oMtip.actInv(data.oMi[jid]).act(model.inertias[jid])
    b = np.asarray(bending_axis, dtype=float)
    t = np.cross(b, np.array([1.0, 0.0, 0.0]))
    M6 = total.matrix()
    uw = np.concatenate([t, np.zeros(3)])
    ut = np.concatenate([np.zeros(3), b])
    return float(uw @ M6 @ uw), float(uw @ M6 @ ut), float(ut @ M6 @ ut)
