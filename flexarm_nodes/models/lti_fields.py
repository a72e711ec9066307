"""Robot-file sections shared by the single-link linear models (assumed modes, FEM).

Every reader takes :class:`~flexarm_nodes.models.spec.Fields`, so a malformed value raises a
ConfigError naming file, field, value and accepted range. Schema: docs/linear.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.physical_limits import PhysicalLimits, stop_contact_frequency
from flexarm_nodes.models.sensors import ChannelSpec
from flexarm_nodes.models.spec import Fields

INF = float('inf')
#: contact frequency bound: f_c <= Nyquist(internal step) / CONTACT_NYQUIST_FRACTION
CONTACT_NYQUIST_FRACTION = 10.0


@dataclass(frozen=True)
class HubSpec:
    joint_name: str
    joint_damping: float     # N·m·s/rad, viscous, on the joint
    inertia: float           # kg·m², hub and gear output side
    radius: float            # m, axis to clamp
    gear_ratio: float
    rotor_inertia: float     # kg·m², motor side (reflected as N² J_rotor)
    torque_limit: float      # N·m at the joint


@dataclass(frozen=True)
class GaugeSpec:
    channel: ChannelSpec
    position: float          # m from the clamp


def read_hub(f: Fields) -> HubSpec:
    """`joint`, `hub` and `actuator` sections."""
    j = f.sub('joint', {})
    h = f.sub('hub')
    a = f.sub('actuator')
    return HubSpec(
        joint_name=j.text('name', 'hub'),
        joint_damping=j.num('damping', 0.0, low=0.0, unit='N·m·s/rad'),
        inertia=h.num('inertia', low=0.0, high=1e12, unit='kg·m²'),
        radius=h.num('radius', 0.0, low=0.0, high=1.0, unit='m'),
        gear_ratio=a.num('gear_ratio', 1.0, low=0.0, low_open=True, high=1e4),
        rotor_inertia=a.num('rotor_inertia', 0.0, low=0.0, high=1.0, unit='kg·m²'),
        torque_limit=a.num('torque_limit', low=0.0, low_open=True, high=1e4, unit='N·m'))


def read_limits(f: Fields, torque_limit: float) -> PhysicalLimits:
    """The hub's physical limits: optional `joint.stops` {position: [min, max] [rad],
    stiffness [N·m/rad], damping [N·m·s/rad]} (absent or null: no stops) and optional
    `actuator.no_load_speed` [rad/s] (absent or null: no torque–speed line), with the
    actuator's torque_limit [N·m]. Errors name the field."""
    j = f.sub('joint', {})
    a = f.sub('actuator')
    kw: dict = {'torque_limit': torque_limit}
    if j.raw('stops', None) is not None:
        st = j.sub('stops')
        lo, hi = st.vector('position', 2, unit='rad')
        if not lo < hi:
            raise st.fail('position', [lo, hi], 'expected [min, max] with min < max [rad]')
        kw.update(position_min=lo, position_max=hi,
                  stop_stiffness=st.num('stiffness', low=0.0, low_open=True, high=1e9,
                                        unit='N·m/rad'),
                  stop_damping=st.num('damping', 0.0, low=0.0, high=1e6, unit='N·m·s/rad'))
    if a.raw('no_load_speed', None) is not None:
        kw['no_load_speed'] = a.num('no_load_speed', low=0.0, low_open=True, high=1e4,
                                    unit='rad/s')
    try:
        return PhysicalLimits.build(1, **kw)
    except ConfigError as err:     # ranges are checked above; kept for a clear context
        raise ConfigError(f'{f.source}: joint.stops / actuator: {err}') from None


def check_contact(f: Fields, limits: PhysicalLimits, M: np.ndarray,
                  internal_step: float) -> float:
    """Contact frequency f_c = √(k / J_c) / 2π [Hz] of the stops, J_c = 1 / (M⁻¹)[0, 0] the
    inertia the hub shows at high frequency (elastic coordinates free: the smallest, so the
    highest f_c). Raises ConfigError on `joint.stops.stiffness` if f_c exceeds a tenth of the
    Nyquist rate 1 / (2 h) of the internal step h; returns f_c (0 without stops)."""
    if not limits.has_stops:
        return 0.0
    J = 1.0 / float(np.linalg.inv(M)[0, 0])
    k = float(limits.stop_stiffness[0])
    fc = float(stop_contact_frequency(k, J))
    f_max = 1.0 / (2.0 * internal_step) / CONTACT_NYQUIST_FRACTION
    if fc > f_max:
        raise ConfigError(f'{f.source}: joint.stops.stiffness = {k:g}: contact frequency '
                          f'{fc:.0f} Hz on the hub inertia {J:.3g} kg·m² must be <= '
                          f'{f_max:g} Hz (a tenth of the Nyquist rate of the '
                          f'{internal_step * 1e3:g} ms internal step): expected <= '
                          f'{J * (2 * math.pi * f_max) ** 2:.4g} [N·m/rad]')
    return fc


def _channel(c: Fields, name: str, unit: str) -> ChannelSpec:
    sat = c.raw('saturation', None)
    saturation = INF if sat is None else c.num('saturation', low=0.0, low_open=True, unit=unit)
    return ChannelSpec(name=name,
                       gain=c.num('gain', 1.0, low=-1e6, high=1e6),
                       offset=c.num('offset', 0.0, low=-1e6, high=1e6, unit=unit),
                       noise_std=c.num('noise_std', 0.0, low=0.0, high=1e6, unit=unit),
                       quantization=c.num('quantization', 0.0, low=0.0, high=1e6, unit=unit),
                       saturation=saturation)


def read_gauges(f: Fields, length: float) -> list[GaugeSpec]:
    """`gauges`: list of {name, position [m], gain, offset, noise_std, quantization,
    saturation [µε]} (position within the link)."""
    out = []
    names = set()
    for g in f.items('gauges'):
        name = g.text('name')
        if name in names:
            raise g.fail('name', name, 'duplicate gauge name')
        names.add(name)
        pos = g.num('position', low=0.0, high=length, unit='m')
        out.append(GaugeSpec(_channel(g, name, 'µε'), pos))
    return out


def read_accelerometer(f: Fields) -> tuple[str, tuple[ChannelSpec, ...]]:
    """Optional `accelerometer`: {frame, gain, offset, noise_std, quantization, saturation
    [m/s²]} → frame id and three channels <frame>_x/_y/_z (absent or null: none)."""
    if f.raw('accelerometer', None) is None:
        return '', ()
    a = f.sub('accelerometer')
    frame = a.text('frame', 'tip_accel')
    return frame, tuple(_channel(a, f'{frame}_{ax}', 'm/s²') for ax in 'xyz')


def read_gravity(f: Fields) -> float:
    return f.num('gravity', 9.81, low=0.0, high=100.0, unit='m/s²')


def check_name(f: Fields) -> str:
    name = f.text('name')
    if not name or not name.replace('_', '').isalnum():
        raise f.fail('name', name, 'expected letters, digits and underscores')
    return name


def positive(f: Fields, key: str, unit: str, high: float = math.inf, default=None) -> float:
    """A number > 0 (and <= high)."""
    if default is None:
        return f.num(key, low=0.0, low_open=True, high=None if math.isinf(high) else high,
                     unit=unit)
    return f.num(key, default, low=0.0, low_open=True,
                 high=None if math.isinf(high) else high, unit=unit)


def fail(f: Fields, key: str, value, why: str) -> ConfigError:
    return f.fail(key, value, why)
