"""The interface every plant model implements (ROS-free; time and dt are arguments).

A plant integrates the arm's dynamics with a fixed internal step and exposes true physical
quantities; :mod:`flexarm_nodes.models.sensors` turns them into what the sensors report.

Conventions: joint order = spec joint order; torque = motor torque at the joint after the
gear [N·m] (the plant clips it at the actuator limit and reports the applied value); PZT
voltages [V] clipped at the PZT limit; strain = surface strain at each gauge [µε] (true,
noise-free, including static offsets due to gravity); tip acceleration = specific force
(a − g) at the accelerometer, in the sensor frame [m/s²]. Output methods return new arrays
(callers may keep them; plant_sim does not copy them again).
"""
from __future__ import annotations

import abc
from collections.abc import Sequence

import numpy as np

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.models.kinematics import Chain
from flexarm_nodes.models.linear import LinearModel


class Plant(abc.ABC):
    """Base class of flexarm plant models."""

    #: robot name (the YAML file's ``name``)
    name: str
    #: actuated joints, in order
    joint_names: tuple[str, ...]
    #: strain gauge ids, in order
    gauge_names: tuple[str, ...]
    #: PZT actuator ids, in order (may be empty)
    pzt_names: tuple[str, ...]
    #: link names that accept disturbance wrenches
    link_names: tuple[str, ...]
    #: frame id of the accelerometer ('' if the robot has none)
    accel_frame: str

    def __init__(self) -> None:
        self.t = 0.0

    # ------------------------------------------------------------ state
    @abc.abstractmethod
    def reset(self, q0: Sequence[float] | None = None, dq0: Sequence[float] | None = None,
              *, static: bool = True) -> None:
        """Set joint positions/velocities (default: zeros), t = 0.

        static=True starts the elastic coordinates at their static equilibrium under gravity
        (at rest, no ringing); False starts them undeformed.
        """

    @abc.abstractmethod
    def set_elastic_state(self, displacement: Sequence[float],
                          velocity: Sequence[float] | None = None) -> None:
        """Set the elastic coordinates (model-specific order, see `elastic_names`)."""

    @abc.abstractmethod
    def step(self, dt: float, torque: np.ndarray, pzt_voltage: np.ndarray | None = None,
             wrenches: Sequence[Wrench] = ()) -> None:
        """Advance by dt [s] holding the inputs (zero-order hold). Non-finite inputs raise."""

    def step_n(self, dt: float, n: int, torque: np.ndarray,
               pzt_voltage: np.ndarray | None = None, wrenches: Sequence[Wrench] = ()) -> None:
        """Advance by n fixed steps of dt [s] with the inputs held (zero-order hold).

        plant_sim calls this once per constant-input segment (typically one sensor period of
        internal steps). The default loops over `step`; plants override it when they can do
        better (e.g. a cached exact discretisation), which must equal n calls of `step`.
        """
        for _ in range(int(n)):
            self.step(dt, torque, pzt_voltage, wrenches)

    # ------------------------------------------------------------ outputs
    @abc.abstractmethod
    def joint_positions(self) -> np.ndarray: ...

    @abc.abstractmethod
    def joint_velocities(self) -> np.ndarray: ...

    @abc.abstractmethod
    def applied_torque(self) -> np.ndarray:
        """Joint torques applied during the last step (after limits) [N·m]."""

    @abc.abstractmethod
    def strain(self) -> np.ndarray:
        """True surface strain at each gauge [µε]."""

    @abc.abstractmethod
    def tip_acceleration(self) -> np.ndarray:
        """Specific force at the accelerometer in its frame [m/s²] (zeros if none)."""

    @abc.abstractmethod
    def energy(self) -> float:
        """Total mechanical energy: kinetic + elastic + gravity potential [J]."""

    @abc.abstractmethod
    def arm_polylines(self, exaggeration: float = 1.0) -> list[np.ndarray]:
        """Points along each link [m] in the world frame, deflections scaled for display."""

    @abc.abstractmethod
    def natural_frequencies(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Undamped natural frequencies [Hz] of the elastic modes, joints clamped, at q."""

    @abc.abstractmethod
    def linearize(self, q: Sequence[float] | None = None) -> LinearModel:
        """Linearised dynamics about configuration q (default: current), at rest."""

    def kinematics(self) -> Chain | None:
        """The undeformed kinematic chain (joint axes, vibration-plane normals), if known."""
        return None

    # ------------------------------------------------------------ descriptive
    @property
    @abc.abstractmethod
    def elastic_names(self) -> tuple[str, ...]:
        """Names of the elastic coordinates (e.g. modal coordinates, passive joints)."""

    @property
    def n_joints(self) -> int:
        return len(self.joint_names)

    def urdf(self) -> str:
        """URDF text of the arm (for robot_description)."""
        return ''
