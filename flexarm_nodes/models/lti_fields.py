"""Robot-file sections shared by the single-link linear models (assumed modes, FEM).

Every reader takes :class:`~flexarm_nodes.models.spec.Fields`, so a malformed value raises a
ConfigError naming file, field, value and accepted range. Schema: docs/linear.md.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.sensors import ChannelSpec
from flexarm_nodes.models.spec import Fields

INF = float('inf')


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
