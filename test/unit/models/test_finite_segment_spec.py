"""Malformed finite-segment robot files raise ConfigError naming file, field, value, range."""
from __future__ import annotations

import copy

import numpy as np
import pinocchio as pin
import pytest
import yaml

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.kinematics import world_axes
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


def _tilted_arm() -> dict:
    """A 3-joint arm with rotated joint origins, a rigid middle link and an elastic tip link
    (exercises rpy, end frames and unaligned axes)."""
    beam = {'length': 0.4, 'bending_axis': [0.0, 0.6, 0.8],
            'material': {'modulus': 7.0e10, 'density': 2700.0},
            'section': {'width': 0.03, 'thickness': 0.004}, 'segments': 4,
            'damping_ratio': 0.02}
    act = {'torque_limit': 10.0}
    lim = {'position': [-3.0, 3.0], 'velocity': 1.0}
    return {'name': 'tilted', 'model': 'finite_segment',
            'base': {'xyz': [0.1, 0.0, 0.2], 'rpy': [0.0, 0.0, 0.3]},
            'joints': [
                {'name': 'a', 'axis': [0.0, 0.0, 1.0], 'limits': lim, 'actuator': act,
                 'link': {'name': 'la', 'type': 'elastic', 'elastic': beam,
                          'tip': {'mass': 0.2}, 'end': {'xyz': [0.02, 0, 0],
                                                        'rpy': [0.2, -0.1, 0.4]}}},
                {'name': 'b', 'xyz': [0.0, 0.05, 0.0], 'rpy': [0.5, 0.0, 0.0],
                 'axis': [1.0, 1.0, 0.0], 'limits': lim, 'actuator': act,
                 'link': {'name': 'lb', 'type': 'rigid',
                          'body': {'mass': 0.5, 'com': [0.1, 0, 0],
                                   'inertia': [1e-3, 2e-3, 2e-3, 0, 0, 0]},
                          'end': {'xyz': [0.2, 0.0, 0.0], 'rpy': [0.0, 0.3, 0.0]}}},
                {'name': 'c', 'axis': [0.0, 1.0, 0.0], 'limits': lim, 'actuator': act,
                 'link': {'name': 'lc', 'type': 'elastic', 'elastic': beam,
                          'tip': {'mass': 0.1}}}],
            'sensors': {'strain_gauges': [{'name': 'g', 'link': 'lc', 'position': 0.2}],
                        'accelerometer': {'link': 'lc', 'position': 0.3}}}


def test_chain_axes_match_the_dynamics_model(tmp_path):
    """kinematics() (used by the geometric metric) and the pinocchio tree agree on every
    joint's and plane's world axis for a general arm."""
    f = tmp_path / 'tilted.yaml'
    f.write_text(yaml.safe_dump(_tilted_arm()))
    p = build_plant(str(f))
    chain = p.kinematics()
    assert chain.actuated == ('a', 'b', 'c') and chain.planes == ('la', 'lc')
    rng = np.random.default_rng(3)
    for _ in range(5):
        q = rng.uniform(-2, 2, 3)
        x = np.zeros(p.nv)
        x[p._act] = q
        d = p.model.createData()
        pin.forwardKinematics(p.model, d, x)
        axes = world_axes(chain, q)
        for name in ('a', 'b', 'c'):
            jid = p.model.getJointId(name)
            ax = p._arm.joint_axes[jid - 1]
            np.testing.assert_allclose(axes[name], d.oMi[jid].rotation @ ax, atol=1e-12)
        for plane in ('la', 'lc'):
            jid = p.model.getJointId(f'{plane}_e1')
            ax = p._arm.joint_axes[jid - 1]
            np.testing.assert_allclose(axes[plane], d.oMi[jid].rotation @ ax, atol=1e-12)
    # the plant runs: static equilibrium, a few steps, sensors finite
    p.reset([0.1, 0.2, 0.3])
    p.step_n(0.0005, 20, p.gravity_torque())
    assert np.all(np.isfinite(p.strain())) and np.all(np.isfinite(p.tip_acceleration()))
    assert pin.buildModelFromXML(p.urdf()).nv == p.nv


def test_gauge_sign_must_be_plus_or_minus_one(tmp_path):
    d = copy.deepcopy(tudora3_dict())
    d['sensors']['strain_gauges'][0]['sign'] = 0.5
    f = tmp_path / 'sign.yaml'
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(ConfigError, match=r'sign\.yaml: sensors\.strain_gauges\[0\]\.sign = '
                                          r'0\.5: expected 1 or -1'):
        build_plant(str(f))
