"""A model quantity of the arm's configuration, evaluated only when the joints moved.

Some model values a controller needs every cycle are costly to evaluate exactly and change
slowly with the configuration q: the gravity holding torque g(q) and the static gauge strain
ε_s(q) of an arm with elastic links (both need the links' static bending, a Newton solve of
≈ 0.25 ms on tudora3). :class:`ConfigurationModel` evaluates `fn(q)` only when q moved more
than `refresh` [rad] (∞-norm) from where it last did and holds the value between, so its error
is at most max‖∂f/∂q‖·refresh. A non-finite model value is never returned (the last good one
is kept).
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from flexarm_nodes.control.errors import ControlConfigError


class ConfigurationModel:
    """f(q) from `fn(q)` (n values), refreshed when q moved more than `refresh` [rad]."""

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray], n: int,
                 refresh: float = 0.01, what: str = 'model value') -> None:
        if not (refresh >= 0 and np.isfinite(refresh)):
            raise ControlConfigError(f'{what} refresh = {refresh!r}: must be >= 0 rad')
        self.fn = fn
        self.n = int(n)
        self.refresh = float(refresh)
        self.what = what
        self._q: np.ndarray | None = None
        self._value = np.zeros(self.n)
        self.evaluations = 0

    def __call__(self, q) -> np.ndarray:
        q = np.asarray(q, dtype=float)
        if self._q is None or float(np.max(np.abs(q - self._q))) > self.refresh:
            value = np.asarray(self.fn(q), dtype=float).reshape(-1)
            if value.shape != (self.n,):
                raise ControlConfigError(f'{self.what}: expected {self.n} values, got '
                                         f'{value.size}')
            if np.all(np.isfinite(value)):
                self._value = value
            self._q = q.copy()
            self.evaluations += 1
        return self._value


def static_strain_model(plant, refresh: float = 0.005) -> ConfigurationModel | None:
    """The plant's static gauge strain ε_s(q) as a ConfigurationModel (None if its model does
    not give one, e.g. a link moving in a horizontal plane)."""
    from flexarm_nodes.models.plant import Capability

    if Capability.STATIC_STRAIN not in plant.capabilities:
        return None
    return ConfigurationModel(plant.static_strain, len(plant.gauge_names), refresh,
                              'static strain')


def strain_coupling_model(plant, refresh: float = 0.01) -> ConfigurationModel:
    """The plant's joint-to-gauge coupling S(q) (`LinearModel.strain_per_acceleration` of its
    linearisation at q, n_gauges x n_joints flattened) as a ConfigurationModel: the strain
    feedback's gain schedule (control/strain_feedback.py)."""
    n = len(plant.gauge_names) * plant.n_joints
    return ConfigurationModel(lambda q: plant.linearize(q).strain_per_acceleration(), n,
                              refresh, 'strain coupling')
