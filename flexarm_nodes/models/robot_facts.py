"""Robot facts read off a plant through its declared interface (models/plant.py).

What the simulation, the cascade nodes, the tuner and the CLI need to know about a robot:
torque limits, effective joint inertias, sensor channels, the gravity holding torque and the
elastic rest state. Every function takes a :class:`~flexarm_nodes.models.plant.Plant` and
asks only what the interface declares (robot facts and :class:`Capability` membership),
never probing the object.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.sensors import ChannelSpec

ACCEL_AXES = ('x', 'y', 'z')


def gauge_channels(plant: Plant) -> tuple[ChannelSpec, ...]:
    """The plant's strain-gauge channels (perfect ones named after its gauges if it gives
    none)."""
    if plant.gauge_channels:
        return tuple(plant.gauge_channels)
    return tuple(ChannelSpec(n) for n in plant.gauge_names)


def accel_channels(plant: Plant) -> tuple[ChannelSpec, ...]:
    """The accelerometer's three channels (x, y, z; perfect ones if the plant has none)."""
    if plant.accel_channels:
        return tuple(plant.accel_channels)
    return tuple(ChannelSpec(a) for a in ACCEL_AXES)


def accel_noise_variance(plant: Plant) -> float:
    """Largest noise variance of the accelerometer channels [(m/s²)²] (0 without)."""
    return float(max((c.noise_std for c in plant.accel_channels), default=0.0)) ** 2


def gauge_noise_floor(plant: Plant, default: float = 0.5) -> float:
    """Largest noise standard deviation of the gauges [µε] (`default` without gauges)."""
    return float(max((c.noise_std for c in plant.gauge_channels), default=default))


def torque_limits(plant: Plant) -> np.ndarray:
    """Actuator torque limits [N·m], (n_joints,) (inf where the plant gives none)."""
    return np.broadcast_to(np.asarray(plant.torque_limits, dtype=float),
                           (plant.n_joints,)).copy()


def position_limits(plant: Plant) -> np.ndarray:
    """Joint ranges [rad], (n_joints, 2) rows (min, max) (±inf where none)."""
    return np.array(plant.position_limits, dtype=float).reshape(plant.n_joints, 2)


def velocity_limits(plant: Plant) -> np.ndarray:
    """Joint speed limits [rad/s], (n_joints,) (inf where none)."""
    return np.broadcast_to(np.asarray(plant.velocity_limits, dtype=float),
                           (plant.n_joints,)).copy()


def joint_inertia(plant: Plant) -> np.ndarray:
    """Effective joint inertias [kg·m²]: diagonal of the linearised mass matrix (1 where it
    is not finite and positive, or if the plant cannot linearise)."""
    try:
        M = np.asarray(plant.linearize().M, dtype=float)
        J = np.diag(M)[:plant.n_joints].copy()
    except (NotImplementedError, ValueError, np.linalg.LinAlgError):
        return np.ones(plant.n_joints)
    return np.where(np.isfinite(J) & (J > 0), J, 1.0)


def holding_torque(plant: Plant, q: Sequence[float] | None = None) -> np.ndarray:
    """Joint torques holding the arm at rest at q [N·m]: the plant's gravity_torque(q) if
    it has the GRAVITY_TORQUE capability, else zeros (no gravity load on the joints)."""
    if Capability.GRAVITY_TORQUE in plant.capabilities:
        return np.asarray(plant.gravity_torque(q), dtype=float)
    return np.zeros(plant.n_joints)


def elastic_rest(plant: Plant, n_elastic: int, q: Sequence[float] | None = None
                 ) -> np.ndarray:
    """The elastic coordinates at static equilibrium at q: the plant's elastic_rest(q) if it
    has the ELASTIC_REST capability, else zeros (n_elastic of them)."""
    if Capability.ELASTIC_REST in plant.capabilities:
        return np.asarray(plant.elastic_rest(q), dtype=float)
    return np.zeros(n_elastic)
