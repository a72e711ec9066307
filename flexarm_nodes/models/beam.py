"""Euler–Bernoulli cantilever closed forms (ROS-free): frequencies, static deflection, modes.

Uniform clamped-free beam of length L, flexural rigidity EI [N·m²] and mass per length ρA
[kg/m], optionally with a tip mass M [kg] and tip rotary inertia J [kg·m²]. With
w(x) = A(cos βx − cosh βx) + B(sin βx − sinh βx) (clamped at x = 0) the free-end conditions

    EI w''(L)  =  J ω² w'(L)        (bending moment balances the tip inertia's rotation)
    EI w'''(L) = −M ω² w(L)         (shear force balances the tip mass)

give, with λ = βL, μ = M/(ρA L), j = J/(ρA L³), the characteristic equation

    1 + cos λ cosh λ + μλ (cos λ sinh λ − sin λ cosh λ)
      − jλ³ (sin λ cosh λ + cos λ sinh λ) + μ j λ⁴ (1 − cos λ cosh λ) = 0,

and ω = λ² √(EI / (ρA L⁴)). (Limits: j → ∞ gives tan λ + tanh λ = 0, clamped-guided;
μ, j → ∞ gives cos λ cosh λ = 1, clamped-clamped.) The function is evaluated divided by
cosh λ so high modes stay finite; roots are bracketed on a grid and refined with brentq.
The signs are checked against a fine finite-element model in test/unit/models/test_beam.py.

Static tip deflection under a tip load P: δ = P L³ / (3 EI).
"""
from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from flexarm_nodes.errors import ModelError


def characteristic(lam: float, mu: float = 0.0, j: float = 0.0) -> float:
    """The clamped-free characteristic function (module docstring) divided by cosh λ."""
    c, s = math.cos(lam), math.sin(lam)
    th = math.tanh(lam)
    ich = 1.0 / math.cosh(lam) if lam < 700 else 0.0
    return (ich + c + mu * lam * (c * th - s) - j * lam ** 3 * (s + c * th)
            + mu * j * lam ** 4 * (ich - c))


def eigenvalues(n: int, mu: float = 0.0, j: float = 0.0) -> np.ndarray:
    """First n roots λ_i = β_i L of the characteristic equation (ascending)."""
    if n < 1:
        raise ModelError(f'eigenvalues: n = {n}: must be >= 1')
    if mu < 0 or j < 0 or not (math.isfinite(mu) and math.isfinite(j)):
        raise ModelError(f'eigenvalues: mu = {mu}, j = {j}: must be finite and >= 0')
    roots: list[float] = []
    step = 0.02
    a, fa = 1e-6, characteristic(1e-6, mu, j)
    while len(roots) < n:
        b = a + step
        fb = characteristic(b, mu, j)
        if fa == 0.0:
            roots.append(a)
        elif fa * fb < 0:
            roots.append(brentq(characteristic, a, b, args=(mu, j), xtol=1e-14, rtol=1e-15))
        a, fa = b, fb
        if a > 10.0 * (n + 2) * math.pi:
            raise ModelError(f'eigenvalues: found only {len(roots)} of {n} roots')
    return np.array(roots[:n])


def natural_frequencies(n: int, length: float, ei: float, rho_a: float,
                        tip_mass: float = 0.0, tip_inertia: float = 0.0) -> np.ndarray:
    """First n clamped-free natural frequencies [Hz]: f_i = λ_i² √(EI/(ρA L⁴)) / (2π)."""
    mu = tip_mass / (rho_a * length)
    j = tip_inertia / (rho_a * length ** 3)
    lam = eigenvalues(n, mu, j)
    return lam ** 2 * math.sqrt(ei / (rho_a * length ** 4)) / (2.0 * math.pi)


def static_tip_deflection(load: float, length: float, ei: float) -> float:
    """Tip deflection of a cantilever under a tip load P [N]: δ = P L³ / (3 EI) [m]."""
    return load * length ** 3 / (3.0 * ei)


def _shape_raw(y: np.ndarray, lam: float, mu: float, deriv: int) -> np.ndarray:
    """d^k/d(βx)^k of ψ = (cos y − cosh y) + r (sin y − sinh y), y = βx, in stable form.

    r = B/A from the shear condition; cosh y + r sinh y = e^{−y} + (1 + r) sinh y with
    1 + r = (b2 − a2)/b2 computed without cancellation (b2 < 0 for λ > 0).
    """
    c, s = math.cos(lam), math.sin(lam)
    em = math.exp(-lam)
    # a2, b2 divided by cosh λ (row of the shear condition)
    ich = 1.0 / math.cosh(lam) if lam < 700 else 0.0
    th = math.tanh(lam)
    a2 = s * ich - th + mu * lam * (c * ich - 1.0)
    b2 = -(c * ich + 1.0) + mu * lam * (s * ich - th)
    r = -a2 / b2
    one_r_ch = (-c - s - em + mu * lam * (s - c + em)) / b2   # (1 + r) · cosh λ
    # sinh y · (1 + r) = (1 + r) cosh λ · sinh y / cosh λ, sinh y / cosh λ stable:
    den = 1.0 + math.exp(-2.0 * lam)
    sh_over = (np.exp(y - lam) - np.exp(-y - lam)) / den
    ch_over = (np.exp(y - lam) + np.exp(-y - lam)) / den
    hyp_s = np.exp(-y) + one_r_ch * sh_over      # cosh y + r sinh y
    hyp_c = -np.exp(-y) + one_r_ch * ch_over     # sinh y + r cosh y
    cy, sy = np.cos(y), np.sin(y)
    k = deriv % 4
    if k == 0:
        return cy + r * sy - hyp_s
    if k == 1:
        return -sy + r * cy - hyp_c
    if k == 2:
        return -cy - r * sy - hyp_s
    return sy - r * cy - hyp_c


def mode_shape(x: np.ndarray | float, length: float, lam: float, deriv: int = 0,
               mu: float = 0.0) -> np.ndarray:
    """Clamped-free mode shape φ(x) (or its deriv-th x-derivative, deriv 0..3).

    λ from :func:`eigenvalues` with the same μ (tip rotary inertia enters only through λ
    here; the shape uses the shear condition). Normalised so ∫₀ᴸ φ² dx = L and φ''(0) > 0
    (without tip mass: φ = cosh βx − cos βx − σ (sinh βx − sin βx), φ(L) = ±2).
    Evaluated in a form that stays accurate for high modes (no cosh − sinh cancellation).
    """
    if deriv not in (0, 1, 2, 3):
        raise ModelError(f'mode_shape: deriv = {deriv}: must be 0..3')
    xi = np.asarray(x, dtype=float) / length
    scale = _mode_scale(lam, mu)
    return scale * (lam / length) ** deriv * _shape_raw(lam * xi, lam, mu, deriv)


_SCALE_CACHE: dict[tuple[float, float], float] = {}


def _mode_scale(lam: float, mu: float) -> float:
    key = (lam, mu)
    if key not in _SCALE_CACHE:
        xg, wg = np.polynomial.legendre.leggauss(max(64, int(4 * lam) + 16))
        xi = 0.5 * (xg + 1.0)
        raw = _shape_raw(lam * xi, lam, mu, 0)
        norm = math.sqrt(float(np.sum(0.5 * wg * raw ** 2)))
        sign = math.copysign(1.0, float(_shape_raw(np.array([0.0]), lam, mu, 2)[0]))
        _SCALE_CACHE[key] = sign / norm
    return _SCALE_CACHE[key]


def _segment_transfer(length: float, ei: float, rho_a: float, omega: float) -> np.ndarray:
    """Transfer matrix of [w, w', M = EI w'', V = EI w'''] over a uniform segment at ω."""
    beta = (rho_a * omega ** 2 / ei) ** 0.25

    def S(x: float) -> np.ndarray:
        c, s = math.cos(beta * x), math.sin(beta * x)
        ch, sh = math.cosh(beta * x), math.sinh(beta * x)
        b2, b3 = ei * beta ** 2, ei * beta ** 3
        return np.array([[c, s, ch, sh],
                         [-beta * s, beta * c, beta * sh, beta * ch],
                         [-b2 * c, -b2 * s, b2 * ch, b2 * sh],
                         [b3 * s, -b3 * c, b3 * sh, b3 * ch]])
    return S(length) @ np.linalg.inv(S(0.0))


def stepped_characteristic(omega: float, segments, tip_mass: float = 0.0,
                           tip_inertia: float = 0.0) -> float:
    """det of the free-end conditions of a stepped clamped-free beam at ω (transfer matrices;
    segments: (length, EI, ρA) from the clamp). Zero at the natural frequencies.

    State s = [w, w', M, V] continuous across steps; clamp: w = w' = 0; tip:
    M_L = J ω² w'_L and V_L = −m ω² w_L (the conditions of the module docstring)."""
    T = np.eye(4)
    for length, ei, rho_a in segments:
        T = _segment_transfer(length, ei, rho_a, omega) @ T
    cols = T[:, 2:4]
    w2 = omega ** 2
    r1 = cols[2] - tip_inertia * w2 * cols[1]
    r2 = cols[3] + tip_mass * w2 * cols[0]
    scale = np.abs(cols).max()
    return float((r1[0] * r2[1] - r1[1] * r2[0]) / scale ** 2)


def stepped_natural_frequencies(n: int, segments, tip_mass: float = 0.0,
                                tip_inertia: float = 0.0) -> np.ndarray:
    """First n natural frequencies [Hz] of a stepped clamped-free Euler–Bernoulli beam with a
    tip mass/inertia: roots of :func:`stepped_characteristic`, bracketed on a grid in √ω
    (roots are about evenly spaced there) and refined with brentq."""
    segs = [(float(a), float(b), float(c)) for a, b, c in segments]
    if not segs or any(a <= 0 or b <= 0 or c <= 0 for a, b, c in segs):
        raise ModelError(f'stepped_natural_frequencies: segments {segs}: need positive '
                         f'length, EI and rho_a')
    L = sum(s[0] for s in segs)
    c_min = min((b / c) ** 0.25 for _, b, c in segs)
    ds = 0.01 * math.pi * c_min / L      # 1/100 of the uniform-beam root spacing in √ω

    def f(s: float) -> float:
        return stepped_characteristic(s * s, segs, tip_mass, tip_inertia)

    roots: list[float] = []
    a = ds * 0.5
    fa = f(a)
    while len(roots) < n:
        b = a + ds
        fb = f(b)
        if fa * fb < 0:
            roots.append(brentq(f, a, b, xtol=1e-13, rtol=1e-14))
        a, fa = b, fb
        if a > 100 * (n + 2) * math.pi * c_min / L * 10:
            raise ModelError(f'stepped_natural_frequencies: found {len(roots)} of {n} roots')
    return np.array(roots[:n]) ** 2 / (2 * math.pi)
