"""Closed-form (or reference-model) natural frequencies to print next to flexarm's own.

Preferred: the plant's CLOSED_FORM_FREQUENCIES capability (all shipped plants have it),
``closed_form_frequencies(n)`` described by ``closed_form_note``: piezo_link the
Euler–Bernoulli characteristic equation of the strip, fem_link the exact stepped-section
cantilever (transfer matrices), tudora3 each elastic link as a cantilever carrying the
downstream arm as a rigid tip body (q = 0). Fallback: a REDUCED_MODEL plant's clamped
reduced model (e.g. IIRS), else none.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.models.plant import Capability, Plant


@dataclass(frozen=True)
class Reference:
    """Reference frequencies [Hz] in mode order (nan where none) and what they are."""

    hz: tuple[float, ...]
    note: str


def _padded(hz, n: int) -> tuple[float, ...]:
    hz = [float(f) for f in np.asarray(hz, dtype=float)[:n]]
    return tuple(hz) + (float('nan'),) * (n - len(hz))


def reference_frequencies(plant: Plant, n: int = 3) -> Reference:
    """The best available independent reference for the plant's first n clamped modes
    (module docstring)."""
    caps = plant.capabilities
    if Capability.CLOSED_FORM_FREQUENCIES in caps:
        return Reference(_padded(plant.closed_form_frequencies(n), n), plant.closed_form_note)
    if Capability.REDUCED_MODEL in caps:
        lin, _ = plant.reduced_model(clamped=True)
        hz = np.sort(np.sqrt(np.clip(np.linalg.eigvals(np.linalg.solve(lin.M, lin.K)).real,
                                     0, None)) / (2 * np.pi))
        return Reference(_padded(hz, n), 'reduced model (no closed form)')
    return Reference((float('nan'),) * n, 'no closed form for this model')
