"""Malformed finite-segment robot files raise ConfigError naming file, field, value, range."""
from __future__ import annotations

import copy

import pytest
import yaml

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.registry import build_plant

from .finite_segment_robots import tudora3_dict


def _set(d: dict, path: tuple, value):
    node = d
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value


_DELETE = object()
_UPPER = ('joints', 1, 'link', 'elastic')


@pytest.mark.parametrize('path, value, match', [
    (_UPPER + ('material', 'modulus'), -7e10,
     r'joints\[1\]\.link\.elastic\.material\.modulus = -7.*must be > 0 \[Pa\]'),
    (_UPPER + ('material', 'modulus'), '70e9',
     r'joints\[1\]\.link\.elastic\.material\.modulus = \'70e9\': expected a number'),
    (_UPPER + ('section', 'thickness'), 0.0,
     r'joints\[1\]\.link\.elastic\.section\.thickness = 0.0: must be > 0 \[m\]'),
    (_UPPER + ('segments',), 0, r'joints\[1\]\.link\.elastic\.segments = 0: must be in'),
    (_UPPER + ('segments',), 2.5, r'segments = 2.5: expected an integer'),
    (_UPPER + ('bending_axis',), [1.0, 0.0, 0.0],
     r'bending_axis = \[1.0, 0.0, 0.0\]: must be perpendicular'),
    (_UPPER + ('bending_axis',), [0.0, 0.0], r'bending_axis = \[0.0, 0.0\]: expected 3'),
    (_UPPER + ('damping_ratio',), 1.5, r'damping_ratio = 1.5: must be <= 1'),
    (_UPPER + ('length',), _DELETE, r'missing field joints\[1\]\.link\.elastic\.length'),
    (('joints', 0, 'limits', 'position'), [3.0, -3.0],
     r'joints\[0\]\.limits\.position = \[3.0, -3.0\]: expected \[lower, upper\]'),
    (('joints', 0, 'planner_limits', 'velocity'), 5.0,
     r'joints\[0\]\.planner_limits\.velocity = 5.0: must be <= 2'),
    (('joints', 0, 'actuator', 'torque_limit'), -1.0, r'torque_limit = -1.0: must be > 0'),
    (('joints', 0, 'link', 'body', 'inertia'), [1.0, 0.1, 0.1, 0, 0, 0],
     r'inertia = .*not a physical inertia'),
    (('joints', 0, 'link', 'type'), 'wobbly', r'type = \'wobbly\': expected one of'),
    (('joints', 2, 'name'), 'joint1',
     r"joints = \['joint1'\]: joint and link names must be unique"),
    (('sensors', 'strain_gauges', 0, 'link'), 'turret',
     r'strain_gauges\[0\]\.link = \'turret\': expected one of upper_arm, forearm'),
    (('integration', 'step'), 0.001, r'integration\.step = 0.001: must be <= 0.0005'),
    (('gravity',), [0, 0, 'down'], r'gravity = .*expected a list of numbers'),
])
def test_malformed_field_raises_config_error(tmp_path, path, value, match):
    d = copy.deepcopy(tudora3_dict())
    _set(d, path, value)
    f = tmp_path / 'broken.yaml'
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(ConfigError, match=r'broken\.yaml: (.*[.\]])?' + match):
        build_plant(str(f))


def test_not_a_mapping(tmp_path):
    f = tmp_path / 'list.yaml'
    f.write_text(yaml.safe_dump({'name': 'x', 'model': 'finite_segment', 'joints': {'a': 1}}))
    with pytest.raises(ConfigError, match=r'list\.yaml: joints = .*expected a list'):
        build_plant(str(f))
