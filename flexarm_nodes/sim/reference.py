"""Closed-form (or reference-model) natural frequencies to print next to flexarm's own.

- plants with ``closed_form_frequencies(n)`` (piezo_link, fem_link): that (the
  Euler–Bernoulli characteristic equation of the uniform / stepped cantilever);
- assumed_modes (piezo_link): the Euler–Bernoulli clamped-free characteristic equation of
  the uniform strip with its tip mass/inertia (models/beam.py), modes 1..n.
- fem (fem_link): the section varies along the link, so there is no closed form; the
  reference is the IIRS-reduced 4-DOF model (hub clamped), seed 001 Table 3.
- finite_segment (tudora3): each elastic link as a uniform cantilever clamped at its joint,
  first mode, arm straight (q = 0): the forearm carries its tip payload (exact closed-form
  setting); the upper arm carries everything downstream lumped at its tip as a mass plus a
  rotary inertia about the bending axis (rods about their end, m L²/3, point masses m d²),
  an approximation (the lumped body's centre of mass is not at the tip).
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
        kind = 'uniform strip' if hasattr(plant, 'modal_model') else 'stepped section'
        return Reference(tuple(hz) + (float('nan'),) * (n - len(hz)),
                         f'Euler-Bernoulli characteristic equation ({kind}, exact '
                         'transfer matrices)')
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
    spec = getattr(plant, 'spec', None)
    if spec is not None and hasattr(spec, 'joints'):
        return _segment_reference(plant, spec, n)
    return Reference((float('nan'),) * n, 'no closed form for this model')


def _segment_reference(plant: Plant, spec, n: int) -> Reference:
    links = spec.links
    out = []
    for i, lk in enumerate(links):
        e = lk.elastic
        if e is None:
            continue
        axis = np.asarray(e.bending_axis, dtype=float)
        mass = lk.tip.mass
        inertia = float(axis @ np.asarray(lk.tip.inertia) @ axis)
        d = 0.0  # distance from this link's tip along the straight arm
        for down in links[i + 1:]:
            m_body = down.body.mass
            mass += m_body
            inertia += m_body * d ** 2 + float(axis @ np.asarray(down.body.inertia) @ axis)
            length = down.elastic.length if down.elastic is not None else float(
                np.linalg.norm(down.end_xyz))
            if down.elastic is not None:
                m_rod = down.elastic.mass
                mass += m_rod
                inertia += m_rod * (d ** 2 + d * length + length ** 2 / 3)
            d += length
            mass += down.tip.mass
            inertia += down.tip.mass * d ** 2 + float(axis @ np.asarray(down.tip.inertia) @ axis)
        rho_a = e.density * e.area
        out.append(float(beam.natural_frequencies(1, e.length, e.EI, rho_a, mass, inertia)[0]))
    # order like the plant's modes: by frequency
    out = sorted(out)[:n]
    return Reference(tuple(out) + (float('nan'),) * (n - len(out)),
                     'cantilever per elastic link, downstream arm lumped at its tip '
                     '(first mode of each link; approximate for links carrying others)')
