"""Gravity feed-forward for the velocity loop: the torque g(q) that holds the arm at rest.

With τ = PI(v_ref − v) + g(q) the velocity loop holds the arm against gravity from its first
cycle (a controller that starts, restarts or takes over from the plant's brake does not let
the arm sag while its integrator winds up); the integrator carries only what g misses.

An exact g(q) can be costly (tudora3's includes the static bending of the elastic links), so
:class:`GravityFeedForward` is a :class:`~flexarm_nodes.control.configuration_model.
ConfigurationModel`: evaluated when the joints moved more than `refresh` [rad], held between;
the feed-forward error is then at most max‖∂g/∂q‖·refresh (≈ 0.07 N·m on tudora3 with the
default 0.01 rad), which the PI integrator removes.
"""
from __future__ import annotations

from collections.abc import Callable

import numpy as np

from flexarm_nodes.control.configuration_model import ConfigurationModel


class GravityFeedForward(ConfigurationModel):
    """g(q) [N·m] from `fn(q)`, refreshed when q moved more than `refresh` [rad]."""

    def __init__(self, fn: Callable[[np.ndarray], np.ndarray], n: int,
                 refresh: float = 0.01) -> None:
        super().__init__(fn, n, refresh, 'gravity torque')
