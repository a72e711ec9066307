"""The interface every plant model implements (ROS-free; time and dt are arguments).

A plant integrates the arm's dynamics with a fixed internal step and exposes true physical
quantities; :mod:`flexarm_nodes.models.sensors` turns them into what the sensors report.

Conventions: joint order = spec joint order; torque = motor torque at the joint after the
gear [N·m] (the plant applies its :class:`~flexarm_nodes.models.physical_limits.
PhysicalLimits` and reports the applied value); PZT voltages [V] clipped at the PZT limit;
strain = surface strain at each gauge [µε] (true, noise-free, including static offsets due
to gravity); tip acceleration = specific force (a − g) at the accelerometer, in the sensor
frame [m/s²]. Output methods return new arrays (callers may keep them; plant_sim does not
copy them again).

What a plant offers, in three tiers (in the spirit of rosbags' ``StorageProtocol`` and its
plugin table: callers ask the declared interface, they never probe an object with getattr):

1. **Abstract methods** (below): every plant implements them.
2. **Robot facts**, data every plant sets in its constructor (:func:`check_plant` verifies
   them; :func:`~flexarm_nodes.models.registry.build_plant` runs it on every plant it
   builds), "none" spelled as a value, never as a missing attribute:

   ===================  ===========  ====================================================
   torque_limits        (n,) float   actuator torque limit at the joint [N·m], > 0 (inf: none)
   position_limits      (n, 2) float joint range [rad], min < max (±inf: none)
   velocity_limits      (n,) float   joint speed limit [rad/s], > 0 (inf: none)
   gauge_channels       tuple        one ChannelSpec per gauge_names entry, same order
   accel_channels       tuple        three ChannelSpecs (x, y, z) if accel_frame, else ()
   internal_step        float        the plant's own integration step [s], > 0 (the step at
                                     which it evaluates its nonlinear limits)
   n_report             int          elastic modes worth reporting (>= 0)
   ===================  ===========  ====================================================

   plus :attr:`Plant.physical_limits` (default: the torque limits only, no stops and no
   torque–speed curve) - the limits the plant's integrator actually enforces.
3. **Optional capabilities**, declared in the class attribute ``capabilities`` (a frozenset
   of :class:`Capability`). The base class defines every capability method and makes it
   raise :class:`CapabilityError`; a plant that declares a capability must override its
   method (checked when the subclass is created). Callers test membership:
   ``if Capability.GRAVITY_TORQUE in plant.capabilities: plant.gravity_torque(q)``.

Why a frozenset of an Enum rather than ``runtime_checkable`` Protocols: an ``isinstance``
check against a Protocol only tests that attribute names exist - the same thing getattr
probing did - and says nothing about whether the plant meant to offer the feature. A
declared set is data: it is greppable, it is checked against the overridden methods at class
creation, and the convention test (test/unit/models/test_plant_interface.py) iterates it to
call every declared method on every shipped robot and check the returned type and shape.
"""
from __future__ import annotations

import abc
import enum
import math
from collections.abc import Sequence

import numpy as np

from flexarm_msgs_py.values import FrameTransform, Wrench
from flexarm_nodes.errors import ModelError
from flexarm_nodes.models.kinematics import Chain, chain_frames, frame_transform
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.physical_limits import PhysicalLimits
from flexarm_nodes.models.sensors import ChannelSpec


class Capability(str, enum.Enum):
    """Optional plant features; the value is the name of the method that provides it."""

    #: ``gravity_torque(q=None) -> (n_joints,)`` [N·m]: joint torques holding the arm at
    #: rest at q (elastic coordinates at their static equilibrium)
    GRAVITY_TORQUE = 'gravity_torque'
    #: ``closed_form_frequencies(n) -> (<= n,)`` [Hz]: an independent continuum reference
    #: for the first clamped modes; ``closed_form_note`` says what it is
    CLOSED_FORM_FREQUENCIES = 'closed_form_frequencies'
    #: ``elastic_rest(q=None) -> (len(elastic_names),)``: the elastic coordinates at static
    #: equilibrium at q (what ``reset(q, static=True)`` starts from)
    ELASTIC_REST = 'elastic_rest'
    #: ``state() -> (2 n,)``: x = [z; ż] over the coordinates of ``linearize()`` (n = lm.n)
    LINEAR_STATE = 'state'
    #: ``reduced_model(clamped=False) -> (LinearModel, Reduction)``: a reduced-order model
    #: for design (e.g. IIRS onto master DOFs)
    REDUCED_MODEL = 'reduced_model'
    #: ``static_strain(q=None) -> (len(gauge_names),)`` [µε]: the true strain at each gauge
    #: with the arm at rest at q (e.g. gravity bending), what strain feedback removes
    STATIC_STRAIN = 'static_strain'
    #: ``pose_frequencies() -> tuple[PoseModes, ...]``: natural frequencies at the robot
    #: file's named poses next to single-joint closed forms (models/pose_modes.py)
    POSE_FREQUENCIES = 'pose_frequencies'


class CapabilityError(ModelError, NotImplementedError):
    """A plant was asked for an optional capability it does not declare."""


#: the robot facts every plant sets (name -> what it is), see the module docstring
REQUIRED_FACTS = ('torque_limits', 'position_limits', 'velocity_limits', 'gauge_channels',
                  'accel_channels', 'internal_step', 'n_report')


class Plant(abc.ABC):
    """Base class of flexarm plant models (interface tiers: module docstring)."""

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

    # ------------------------------------------------------------ robot facts (required)
    #: actuator torque limits at the joints [N·m], (n,), inf where none
    torque_limits: np.ndarray
    #: joint ranges [rad], (n, 2) rows (min, max), ±inf where none
    position_limits: np.ndarray
    #: joint speed limits [rad/s], (n,), inf where none
    velocity_limits: np.ndarray
    #: sensor models of the gauges (one per gauge_names entry)
    gauge_channels: tuple[ChannelSpec, ...]
    #: sensor models of the accelerometer axes x, y, z (() without an accelerometer)
    accel_channels: tuple[ChannelSpec, ...]
    #: the plant's own integration step [s]
    internal_step: float
    #: elastic modes worth reporting (robot summaries, natural_frequencies())
    n_report: int

    # ------------------------------------------------------------ optional capabilities
    #: the optional capabilities this plant offers (see :class:`Capability`)
    capabilities: frozenset[Capability] = frozenset()
    #: what closed_form_frequencies() is ('' without CLOSED_FORM_FREQUENCIES)
    closed_form_note: str = ''

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        caps = cls.__dict__.get('capabilities', None)
        if caps is None:
            return
        for cap in caps:
            if not isinstance(cap, Capability):
                raise TypeError(f'{cls.__name__}.capabilities: {cap!r} is not a Capability')
            if not any(cap.value in k.__dict__ for k in cls.__mro__ if k is not Plant):
                raise TypeError(f'{cls.__name__} declares {cap.name} but does not define '
                                f'{cap.value}()')

    def __init__(self) -> None:
        self.t = 0.0

    def _missing(self, cap: Capability) -> CapabilityError:
        return CapabilityError(f'{self.name}: this plant does not offer {cap.value}() '
                               f'(capabilities: '
                               f'{", ".join(sorted(c.value for c in self.capabilities))})')

    def gravity_torque(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Capability GRAVITY_TORQUE: joint torques [N·m] holding the arm at rest at q."""
        raise self._missing(Capability.GRAVITY_TORQUE)

    def static_strain(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Capability STATIC_STRAIN: true gauge strain [µε] with the arm at rest at q."""
        raise self._missing(Capability.STATIC_STRAIN)

    def closed_form_frequencies(self, n: int = 3) -> np.ndarray:
        """Capability CLOSED_FORM_FREQUENCIES: continuum reference frequencies [Hz]."""
        raise self._missing(Capability.CLOSED_FORM_FREQUENCIES)

    def elastic_rest(self, q: Sequence[float] | None = None) -> np.ndarray:
        """Capability ELASTIC_REST: static-equilibrium elastic coordinates at q."""
        raise self._missing(Capability.ELASTIC_REST)

    def state(self) -> np.ndarray:
        """Capability LINEAR_STATE: x = [z; ż] over linearize()'s coordinates."""
        raise self._missing(Capability.LINEAR_STATE)

    def reduced_model(self, clamped: bool = False):
        """Capability REDUCED_MODEL: (LinearModel, Reduction) of a reduced-order model."""
        raise self._missing(Capability.REDUCED_MODEL)

    def pose_frequencies(self) -> tuple:
        """Capability POSE_FREQUENCIES: a PoseModes per named pose of the robot file."""
        raise self._missing(Capability.POSE_FREQUENCIES)

    @property
    def physical_limits(self) -> PhysicalLimits:
        """The limits the plant's integrator enforces (default: the torque limits only, no
        stops, no torque–speed line). A plant overrides the property or assigns it."""
        lim = self.__dict__.get('_physical_limits')
        if lim is None:
            return PhysicalLimits.build(self.n_joints, torque_limit=self.torque_limits)
        return lim

    @physical_limits.setter
    def physical_limits(self, limits: PhysicalLimits) -> None:
        if not isinstance(limits, PhysicalLimits):
            raise TypeError(f'physical_limits = {limits!r}: expected a PhysicalLimits')
        self._physical_limits = limits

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

    # ------------------------------------------------------------ frames (/tf)
    # The frame tree of robot_description (`urdf()`, or sim/urdf.py's minimal URDF when it
    # is empty): the defaults follow the undeformed `kinematics()` chain with the minimal
    # URDF's names; a plant with its own URDF overrides all three consistently with it.
    def link_frames(self) -> list[FrameTransform]:
        """Pose of every child link of a movable joint in its parent link at the current
        state (what a robot_state_publisher computes from `description_joint_state()`)."""
        moving, _ = chain_frames(self.kinematics(), self.joint_positions(), self.joint_names)
        return [frame_transform(*f) for f in moving]

    def fixed_frames(self) -> list[FrameTransform]:
        """Poses of the frames fixed to their parent link (tip and sensor frames)."""
        _, fixed = chain_frames(self.kinematics(), np.zeros(self.n_joints), self.joint_names)
        return [frame_transform(*f) for f in fixed]

    def description_joint_state(self) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """(names, positions [rad], velocities [rad/s]) of every movable joint of the URDF,
        elastic ones included (default: the actuated joints)."""
        return self.joint_names, self.joint_positions(), self.joint_velocities()


def check_plant(plant: Plant) -> None:
    """Verify the robot facts of `plant` (module docstring, tier 2).

    Raises ModelError naming the plant, the fact, its value and what was expected.
    """
    n = plant.n_joints

    def bad(fact: str, value, want: str) -> ModelError:
        return ModelError(f'{plant.name}: plant fact {fact} = {value!r}: expected {want}')

    try:
        arrays = {'torque_limits': plant.torque_limits, 'position_limits': plant.position_limits,
                  'velocity_limits': plant.velocity_limits}
        g, acc = plant.gauge_channels, plant.accel_channels
        h, r = plant.internal_step, plant.n_report
    except AttributeError as err:
        raise ModelError(f'{plant.name}: plant {type(plant).__name__} does not set a required '
                         f'robot fact ({err}; required: {", ".join(REQUIRED_FACTS)})') from None
    for fact, shape in (('torque_limits', (n,)), ('position_limits', (n, 2)),
                        ('velocity_limits', (n,))):
        v = arrays[fact]
        try:
            a = np.asarray(v, dtype=float)
        except (TypeError, ValueError):
            a = None
        if a is None or a.shape != shape or np.any(np.isnan(a)):
            raise bad(fact, v, f'a float array of shape {shape} without NaN')
        if fact == 'position_limits':
            if not np.all(a[:, 0] < a[:, 1]):
                raise bad(fact, a.tolist(), 'rows (min, max) with min < max [rad]')
        elif not np.all(a > 0):
            raise bad(fact, a.tolist(), 'values > 0 (inf: none)')
    if not (isinstance(g, tuple) and all(isinstance(c, ChannelSpec) for c in g)
            and len(g) == len(plant.gauge_names)):
        raise bad('gauge_channels', g, f'a tuple of {len(plant.gauge_names)} ChannelSpec')
    n_acc = 3 if plant.accel_frame else 0
    if not (isinstance(acc, tuple) and all(isinstance(c, ChannelSpec) for c in acc)
            and len(acc) == n_acc):
        raise bad('accel_channels', acc, f'a tuple of {n_acc} ChannelSpec')
    if isinstance(h, bool) or not isinstance(h, (int, float)) or not (
            h > 0 and math.isfinite(h)):
        raise bad('internal_step', h, 'a finite number > 0 [s]')
    if isinstance(r, bool) or not isinstance(r, int) or r < 0:
        raise bad('n_report', r, 'an integer >= 0')
    if not isinstance(plant.physical_limits, PhysicalLimits) or \
            plant.physical_limits.n_joints != n:
        raise bad('physical_limits', plant.physical_limits, f'PhysicalLimits for {n} joints')
