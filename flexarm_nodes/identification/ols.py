"""Ordinary least squares on the base parameters ([Liang2024] eqs. 1–2).

    Γ = W_b β + ρ,   β̂ = argmin ‖Γ − W_b β‖²  (numpy lstsq, i.e. SVD)

W_b is the base regressor stacked over the samples, Γ the measured torques in the same
order. The base parameters are identifiable but mix several physical ones, so β̂ says
nothing by itself about physical feasibility (see consistent.feasibility).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.identification.errors import IdentificationError


@dataclass(frozen=True)
class LeastSquaresFit:
    """β̂, the residual RMS [N·m] and the condition number of W_b."""

    beta: np.ndarray
    residual_rms: float
    condition: float


def ordinary_least_squares(Wb: np.ndarray, tau: np.ndarray) -> LeastSquaresFit:
    """β̂ of the module docstring. IdentificationError for mismatched sizes, too few rows
    or non-finite data."""
    Wb, tau = np.asarray(Wb, dtype=float), np.asarray(tau, dtype=float).ravel()
    if Wb.ndim != 2 or Wb.shape[0] != tau.size:
        raise IdentificationError(f'least squares: {tau.size} torques for a regressor of '
                                  f'shape {Wb.shape}: expected one torque per row')
    if Wb.shape[0] < Wb.shape[1]:
        raise IdentificationError(f'least squares: {Wb.shape[0]} rows for {Wb.shape[1]} '
                                  'base parameters: expected at least as many rows')
    if not (np.all(np.isfinite(Wb)) and np.all(np.isfinite(tau))):
        raise IdentificationError('least squares: non-finite regressor or torque samples')
    beta, *_ = np.linalg.lstsq(Wb, tau, rcond=None)
    r = tau - Wb @ beta
    s = np.linalg.svd(Wb, compute_uv=False)
    cond = float(s[0] / s[-1]) if s[-1] > 0 else float('inf')
    return LeastSquaresFit(beta, float(np.sqrt(np.mean(r * r))), cond)
