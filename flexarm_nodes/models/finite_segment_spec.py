"""The robot-file schema of finite-segment arms, parsed into frozen value types.

A finite-segment robot (``model: finite_segment``) is a serial chain of actuated revolute
joints; each joint carries one link, rigid or elastic. An elastic link is a straight beam
along its frame's x axis that bends about one axis (its vibration plane); it is discretised
into rigid segments joined by passive spring-damper joints (rigid finite elements). Every
field is read through :class:`~flexarm_nodes.models.spec.Fields`, so a malformed file raises a
ConfigError naming the file, the field, the value and the accepted range. Field reference:
docs/tudora.md.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.models.sensors import ChannelSpec
from flexarm_nodes.models.spec import Fields


@dataclass(frozen=True)
class Inertial:
    """A rigid body: mass [kg], centre of mass [m] and inertia about the CoM [kg·m²]
    (3×3, symmetric), all in the frame it is attached to."""

    mass: float
    com: np.ndarray
    inertia: np.ndarray

    @staticmethod
    def zero() -> Inertial:
        return Inertial(0.0, np.zeros(3), np.zeros((3, 3)))


@dataclass(frozen=True)
class Actuator:
    """Motor + gear: gear ratio [-], rotor inertia [kg·m²] (reflected through gear² as
    armature), torque limit at the joint [N·m], viscous friction at the joint [N·m·s/rad],
    no-load speed at the joint [rad/s] (the torque that drives the joint falls linearly from
    the torque limit at rest to 0 there; inf: no torque–speed line)."""

    gear: float
    rotor_inertia: float
    torque_limit: float
    viscous_friction: float
    no_load_speed: float = float('inf')

    @property
    def armature(self) -> float:
        """Reflected rotor inertia J_r·N² [kg·m²]."""
        return self.rotor_inertia * self.gear ** 2


@dataclass(frozen=True)
class StopSpec:
    """Hard end stops of a joint: a spring–damper contact [stiffness N·m/rad, damping
    N·m·s/rad] that acts while the joint is beyond `position` = (min, max) [rad] and only
    ever pushes it back (models/physical_limits.py)."""

    position: tuple[float, float]
    stiffness: float
    damping: float


@dataclass(frozen=True)
class ElasticSpec:
    """A beam along the link frame's x axis from 0 to `length`, bending about `bending_axis`
    (unit, ⟂ x): modulus E [Pa], density ρ [kg/m³], section area A [m²], second moment I about
    the bending axis [m⁴], polar-ish section inertia for the segment bodies (Iy+Iz) [m⁴],
    half thickness c in the bending direction [m], `segments` passive joints, modal damping
    ratio ζ of the link's first mode at the damping reference configuration."""

    length: float
    bending_axis: np.ndarray
    modulus: float
    density: float
    area: float
    second_moment: float
    polar_moment: float
    half_thickness: float
    segments: int
    damping_ratio: float

    @property
    def EI(self) -> float:
        return self.modulus * self.second_moment

    @property
    def mass(self) -> float:
        return self.density * self.area * self.length

    @property
    def spacing(self) -> float:
        """Δ = L / n."""
        return self.length / self.segments

    def spring_positions(self) -> np.ndarray:
        """Passive joint positions x_k = (k − ½)Δ, k = 1..n (Wittbrodt's rigid finite
        elements: half segments at both ends)."""
        return (np.arange(self.segments) + 0.5) * self.spacing

    @property
    def spring_stiffness(self) -> float:
        """k = EI / Δ [N·m/rad] for every passive joint."""
        return self.EI / self.spacing


@dataclass(frozen=True)
class LinkSpec:
    """The body moved by one actuated joint. `body`: rigid inertial in the link frame (for an
    elastic link: the clamp/hub at its root); `elastic`: the beam, or None for a rigid link;
    `tip`: rigid inertial in the tip frame (beam end; for rigid links the link frame);
    `end_xyz`/`end_rpy`: where the next joint's origin frame sits in the tip frame."""

    name: str
    body: Inertial
    elastic: ElasticSpec | None
    tip: Inertial
    end_xyz: np.ndarray
    end_rpy: np.ndarray


@dataclass(frozen=True)
class JointSpec:
    """One actuated revolute joint: origin (xyz [m], rpy [rad]) in the previous link's end
    frame (the base frame for the first), unit axis in its own frame, physical limits
    (position [rad], velocity [rad/s]), the planner's limits (velocity [rad/s], acceleration
    [rad/s²]), its actuator, the link it carries and its hard stops (None: none)."""

    name: str
    xyz: np.ndarray
    rpy: np.ndarray
    axis: np.ndarray
    position_limits: tuple[float, float]
    velocity_limit: float
    planner_velocity: float
    planner_acceleration: float
    actuator: Actuator
    link: LinkSpec
    stops: StopSpec | None = None


@dataclass(frozen=True)
class GaugeSpec:
    """A strain gauge on an elastic link at `position` [m] from its root (None: at the first
    passive joint), bonded on the face that is stretched by positive bending (`sign` +1) or
    on the opposite face (−1), reporting through `channel` (gain/offset/noise/… in µε)."""

    link: str
    position: float | None
    channel: ChannelSpec
    sign: float = 1.0


@dataclass(frozen=True)
class AccelSpec:
    """A 3-axis accelerometer on `link` at `position` [m] along its axis (elastic links: on
    the segment there; rigid links: `xyz` in the link frame); channels x, y, z in m/s²."""

    link: str
    position: float | None
    xyz: np.ndarray
    frame: str
    channels: tuple[ChannelSpec, ChannelSpec, ChannelSpec]


@dataclass(frozen=True)
class ArmSpec:
    """A whole finite-segment robot file."""

    name: str
    source: str
    gravity: np.ndarray
    base_xyz: np.ndarray
    base_rpy: np.ndarray
    joints: tuple[JointSpec, ...]
    gauges: tuple[GaugeSpec, ...]
    accel: AccelSpec | None
    step: float
    damping_reference: np.ndarray

    @property
    def links(self) -> tuple[LinkSpec, ...]:
        return tuple(j.link for j in self.joints)

    def link(self, name: str) -> LinkSpec:
        for lk in self.links:
            if lk.name == name:
                return lk
        raise KeyError(name)


# ---------------------------------------------------------------- parsing helpers
def _unit(f: Fields, key: str, default=None) -> np.ndarray:
    v = np.array(f.vector(key, 3, default) if default is not None else f.vector(key, 3))
    n = np.linalg.norm(v)
    if n < 1e-9:
        raise f.fail(key, list(v), 'must be a nonzero vector')
    return v / n


def _inertial(f: Fields) -> Inertial:
    mass = f.num('mass', low=0.0, unit='kg')
    com = np.array(f.vector('com', 3, [0.0, 0.0, 0.0], unit='m'))
    ii = f.vector('inertia', 6, [0.0] * 6, unit='kg·m²')
    ixx, iyy, izz, ixy, ixz, iyz = ii
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    eig = np.linalg.eigvalsh(inertia)
    if eig.min() < -1e-12 or (eig.sum() > 0 and
                              2 * eig.max() > eig.sum() * (1 + 1e-9)):
        raise f.fail('inertia', ii, 'not a physical inertia (need positive semi-definite '
                     'principal moments obeying the triangle inequality) [kg·m²]')
    return Inertial(mass, com, inertia)


def _optional_inertial(f: Fields, key: str) -> Inertial:
    return _inertial(f.sub(key)) if f.has(key) else Inertial.zero()


def _elastic(f: Fields) -> ElasticSpec:
    length = f.num('length', low=0.0, low_open=True, unit='m')
    axis = _unit(f, 'bending_axis')
    if abs(axis[0]) > 1e-6:
        raise f.fail('bending_axis', f.raw('bending_axis'),
                     'must be perpendicular to the link axis x (first component 0)')
    mat = f.sub('material')
    modulus = mat.num('modulus', low=0.0, low_open=True, unit='Pa')
    density = mat.num('density', low=0.0, low_open=True, unit='kg/m³')
    sec = f.sub('section')
    shape = sec.text('shape', 'rectangle', choices=('rectangle', 'custom'))
    if shape == 'rectangle':
        width = sec.num('width', low=0.0, low_open=True, unit='m')
        thick = sec.num('thickness', low=0.0, low_open=True, unit='m')
        area = width * thick
        second = width * thick ** 3 / 12.0
        polar = (width * thick ** 3 + thick * width ** 3) / 12.0
        half = thick / 2.0
    else:
        area = sec.num('area', low=0.0, low_open=True, unit='m²')
        second = sec.num('second_moment', low=0.0, low_open=True, unit='m⁴')
        polar = sec.num('polar_moment', 2 * second, low=0.0, unit='m⁴')
        half = sec.num('half_thickness', low=0.0, low_open=True, unit='m')
    segments = f.integer('segments', low=1, high=200)
    zeta = f.num('damping_ratio', low=0.0, high=1.0)
    return ElasticSpec(length, axis, modulus, density, area, second, polar, half, segments,
                       zeta)


def _link(f: Fields) -> LinkSpec:
    name = f.text('name')
    kind = f.text('type', choices=('rigid', 'elastic'))
    body = _optional_inertial(f, 'body')
    elastic = _elastic(f.sub('elastic')) if kind == 'elastic' else None
    tip = _optional_inertial(f, 'tip')
    end = f.sub('end', {})
    return LinkSpec(name, body, elastic, tip,
                    np.array(end.vector('xyz', 3, [0.0, 0.0, 0.0], unit='m')),
                    np.array(end.vector('rpy', 3, [0.0, 0.0, 0.0], unit='rad')))


def _actuator(f: Fields, planner_velocity: float) -> Actuator:
    """`no_load_speed` (absent or null: none) must exceed the planner's velocity limit, or
    the planned speeds could not be reached."""
    nls = float('inf')
    if f.raw('no_load_speed', None) is not None:
        nls = f.num('no_load_speed', low=0.0, low_open=True, high=1e4, unit='rad/s')
        if not nls > planner_velocity:
            raise f.fail('no_load_speed', nls, f'must be > the planner velocity limit '
                         f'{planner_velocity:g} (planned speeds must be reachable) [rad/s]')
    return Actuator(gear=f.num('gear', 1.0, low=0.0, low_open=True),
                    rotor_inertia=f.num('rotor_inertia', 0.0, low=0.0, unit='kg·m²'),
                    torque_limit=f.num('torque_limit', low=0.0, low_open=True, unit='N·m'),
                    viscous_friction=f.num('viscous_friction', 0.0, low=0.0,
                                           unit='N·m·s/rad'),
                    no_load_speed=nls)


def _stops(f: Fields, position: tuple[float, float]) -> StopSpec | None:
    """`stops` {position: [min, max] rad (default: limits.position), stiffness N·m/rad > 0,
    damping N·m·s/rad >= 0}; absent or null: no stops."""
    if f.raw('stops', None) is None:
        return None
    st = f.sub('stops')
    lo, hi = st.vector('position', 2, list(position), unit='rad')
    if not lo < hi:
        raise st.fail('position', [lo, hi], 'expected [min, max] with min < max [rad]')
    return StopSpec((lo, hi), st.num('stiffness', low=0.0, low_open=True, high=1e9,
                                     unit='N·m/rad'),
                    st.num('damping', 0.0, low=0.0, high=1e7, unit='N·m·s/rad'))


def _joint(f: Fields) -> JointSpec:
    name = f.text('name')
    lim = f.sub('limits')
    pos = lim.vector('position', 2, unit='rad')
    if not pos[0] < pos[1]:
        raise lim.fail('position', pos, 'expected [lower, upper] with lower < upper [rad]')
    vel = lim.num('velocity', low=0.0, low_open=True, unit='rad/s')
    plan = f.sub('planner_limits', {})
    pv = plan.num('velocity', vel, low=0.0, low_open=True, high=vel, unit='rad/s')
    pa = plan.num('acceleration', 1.0, low=0.0, low_open=True, unit='rad/s²')
    return JointSpec(name, np.array(f.vector('xyz', 3, [0.0, 0.0, 0.0], unit='m')),
                     np.array(f.vector('rpy', 3, [0.0, 0.0, 0.0], unit='rad')),
                     _unit(f, 'axis'), (pos[0], pos[1]), vel, pv, pa,
                     _actuator(f.sub('actuator'), pv), _link(f.sub('link')),
                     _stops(f, (pos[0], pos[1])))


def _channel(f: Fields, name: str, unit: str) -> ChannelSpec:
    return ChannelSpec(name=name, gain=f.num('gain', 1.0),
                       offset=f.num('offset', 0.0, unit=unit),
                       noise_std=f.num('noise_std', 0.0, low=0.0, unit=unit),
                       quantization=f.num('quantization', 0.0, low=0.0, unit=unit),
                       saturation=f.num('saturation', float('inf'), low=0.0, low_open=True,
                                        unit=unit) if f.has('saturation') else float('inf'))


def _position_on(f: Fields, links: dict[str, LinkSpec], key_link: str = 'link'):
    link_name = f.text(key_link, choices=tuple(links))
    lk = links[link_name]
    pos = None
    if f.has('position'):
        if lk.elastic is None:
            raise f.fail('position', f.raw('position'),
                         'only for elastic links (use xyz on rigid links)')
        pos = f.num('position', low=0.0, high=lk.elastic.length, unit='m')
    return link_name, pos


def parse_arm(fields: Fields) -> ArmSpec:
    """The ArmSpec of a finite-segment robot file (raises ConfigError naming the field)."""
    name = fields.text('name')
    gravity = np.array(fields.vector('gravity', 3, [0.0, 0.0, -9.81], unit='m/s²'))
    base = fields.sub('base', {})
    joints = tuple(_joint(j) for j in fields.items('joints'))
    if not joints:
        raise fields.fail('joints', [], 'need at least one joint')
    names = [j.name for j in joints] + [j.link.name for j in joints]
    dup = {n for n in names if names.count(n) > 1}
    if dup:
        raise fields.fail('joints', sorted(dup), 'joint and link names must be unique')
    links = {j.link.name: j.link for j in joints}
    elastic_links = tuple(n for n, lk in links.items() if lk.elastic is not None)
    sensors = fields.sub('sensors', {})
    gauges = []
    for g in sensors.items('strain_gauges', []):
        link_name = g.text('link', choices=elastic_links)
        _, pos = _position_on(g, links)
        sign = g.num('sign', 1.0)
        if sign not in (1.0, -1.0):
            raise g.fail('sign', g.raw('sign'), 'expected 1 or -1 (which face the gauge is on)')
        gauges.append(GaugeSpec(link_name, pos, _channel(g, g.text('name'), 'µε'), sign))
    accel = None
    if sensors.has('accelerometer'):
        a = sensors.sub('accelerometer')
        link_name, pos = _position_on(a, links)
        xyz = np.array(a.vector('xyz', 3, [0.0, 0.0, 0.0], unit='m'))
        if pos is None and links[link_name].elastic is not None:
            pos = links[link_name].elastic.length
        aname = a.text('name', 'tip_accel')
        chans = a.sub('channels', {})
        ch = tuple(_channel(chans.sub(ax, {}) if chans.has(ax) else a, f'{aname}_{ax}',
                            'm/s²') for ax in 'xyz')
        accel = AccelSpec(link_name, pos, xyz, a.text('frame', aname), ch)
    integ = fields.sub('integration', {})
    step = integ.num('step', 0.0005, low=1e-6, high=0.0005, unit='s')
    n = len(joints)
    ref = np.array(fields.vector('damping_reference', n, [0.0] * n, unit='rad'))
    return ArmSpec(name, fields.source, gravity,
                   np.array(base.vector('xyz', 3, [0.0, 0.0, 0.0], unit='m')),
                   np.array(base.vector('rpy', 3, [0.0, 0.0, 0.0], unit='rad')),
                   joints, tuple(gauges), accel, step, ref)
