"""Closed-form (or reference-model) natural frequencies to print next to flexarm's own.

Preferred: the plant's own ``closed_form_frequencies(n)`` (all shipped plants have one):
piezo_link the Euler–Bernoulli characteristic equation of the uniform strip, fem_link the
exact stepped-section cantilever (transfer matrices), tudora3 each elastic link as a
cantilever carrying the downstream arm as a rigid tip body (q = 0). Fallbacks for plants
without it: the assumed-mode strip's characteristic equation, the IIRS-reduced model, or
none.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.models import beam
from flexarm_nodes.models.plant import Plant


@dataclass(frozen=True)
class Reference:
    """Reference frequencies [Hz] in mode order (nan where none) and what they are."""

    hz: tuple[float, ...]
    note: str


def reference_frequencies(plant: Plant, n: int = 3) -> Reference:
    """The best available independent reference for the plant's first n clamped modes:
    the plant's own ``closed_form_frequencies(n)`` when it has one, else per model kind."""
    cf = getattr(plant, 'closed_form_frequencies', None)
    if callable(cf):
        hz = [float(f) for f in np.asarray(cf(n), dtype=float)[:n]]
        if hasattr(plant, 'modal_model'):
            note = 'Euler-Bernoulli characteristic equation (uniform strip)'
        elif hasattr(plant, 'reduced_model'):
            note = 'Euler-Bernoulli stepped cantilever (exact transfer matrices)'
        else:
            note = ('Euler-Bernoulli cantilever per elastic link carrying the downstream arm '
                    'as a rigid tip body (q = 0)')
        return Reference(tuple(hz) + (float('nan'),) * (n - len(hz)), note)
    if hasattr(plant, 'modal_model'):
        link = plant.modal_model.link
        hz = beam.natural_frequencies(n, link.length, link.ei, link.rho_a, link.tip_mass,
                                      link.tip_inertia)
        return Reference(tuple(float(f) for f in hz),
                         'Euler-Bernoulli characteristic equation (uniform strip)')
    if hasattr(plant, 'reduced_model'):
        lin, _ = plant.reduced_model(clamped=True)
        hz = np.sort(np.sqrt(np.clip(np.linalg.eigvals(np.linalg.solve(lin.M, lin.K)).real,
                                     0, None)) / (2 * np.pi))[:n]
        return Reference(tuple(float(f) for f in hz) + (float('nan'),) * (n - len(hz)),
                         'IIRS 4-DOF reduced model (no closed form: variable section)')
    return Reference((float('nan'),) * n, 'no closed form for this model')

