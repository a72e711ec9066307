"""A single-link LTI plant that differs from its model: the true plant of a model-error study
(`flexarm sweep`, kind model_error; docs/sweeps.md).

From the nominal plant M z̈ + D ż + K z = B u (z = [θ; η], :class:`LtiSingleLinkPlant`) and a
:class:`PlantMismatch` (f, d, m):

    K'_ηη = f² K_ηη                      every elastic frequency × f (clamped hub: exact)
    D'_ηη = f d D_ηη                     every clamped modal damping ratio × d (modal model)
    M'    = M + m r rᵀ                   a point payload m [kg] at the tip

with r the tip's transverse displacement per unit z: r = [r_tip; w(L)] (the hub column is
the tip radius, the elastic columns the retained shapes at the tip), the Rayleigh–Ritz
addition of a tip mass projected on the retained modes (the same term the assumed-mode
builder adds for a robot file's `tip_mass`). The payload lowers the frequencies further and
couples the modes; B, the sensors, the limits and the wrench rows are the nominal ones.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.lti_plant import LtiSingleLinkPlant
from flexarm_nodes.parameters import param


class MismatchError(ConfigError):
    """A plant mismatch is out of range, or the plant is not a single-link LTI plant."""


@dataclass(frozen=True)
class PlantMismatch:
    """How the true plant differs from its model (module docstring)."""

    frequency_factor: float = field(default=1.0, metadata=param(
        'factor f on every elastic natural frequency', '', low=0.1, high=10.0))
    damping_factor: float = field(default=1.0, metadata=param(
        'factor d on every modal damping ratio', '', low=0.0, high=100.0))
    payload: float = field(default=0.0, metadata=param(
        'point mass added at the tip', 'kg', low=0.0, high=100.0))

    def __post_init__(self) -> None:
        for name, lo, hi in (('frequency_factor', 0.1, 10.0), ('damping_factor', 0.0, 100.0),
                             ('payload', 0.0, 100.0)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
                    or not lo <= v <= hi:
                raise MismatchError(f'{name} = {v!r}: expected a value in [{lo:g}, {hi:g}]')


def tip_vector(plant: LtiSingleLinkPlant) -> np.ndarray:
    """r (n,): the tip's transverse displacement per unit z [m] (module docstring)."""
    r = np.array(plant.shape[-1], dtype=float)
    r[0] = plant.tip_radius
    return r


def mismatched_plant(plant: LtiSingleLinkPlant, mismatch: PlantMismatch) -> LtiSingleLinkPlant:
    """A new plant with M', D', K' of the module docstring; `plant` is left unchanged.
    Raises MismatchError if `plant` is not an LtiSingleLinkPlant."""
    if not isinstance(plant, LtiSingleLinkPlant):
        raise MismatchError(f'plant {type(plant).__name__}: expected an LtiSingleLinkPlant '
                            '(piezo_link, fem_link)')
    f, d, m = mismatch.frequency_factor, mismatch.damping_factor, mismatch.payload
    K, D = plant.K.copy(), plant.D.copy()
    K[1:, 1:] *= f * f
    D[1:, 1:] *= f * d
    r = tip_vector(plant)
    M = plant.M + m * np.outer(r, r)
    return LtiSingleLinkPlant(
        name=plant.name, M=M, D=D, K=K, B=plant.B, C_strain=plant.C_strain, c_acc=plant.c_acc,
        wrench_rows=plant.wrench_rows, shape_x=plant.shape_x, shape=plant.shape,
        hub_radius=plant.hub_radius, tip_radius=plant.tip_radius,
        torque_limit=plant.torque_limit, voltage_limit=plant.voltage_limit,
        gravity=plant.gravity, elastic_names=plant.elastic_names,
        gauge_names=plant.gauge_names, pzt_names=plant.pzt_names,
        gauge_channels=plant.gauge_channels, accel_channels=plant.accel_channels,
        n_report=plant.n_report, joint_name=plant.joint_names[0], link_name=plant.link_name,
        accel_frame=plant.accel_frame, limits=plant.physical_limits,
        internal_step=plant.internal_step)
