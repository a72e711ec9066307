"""Trajectory files (flexarm_nodes/offline/trajectory_file.py): the schema round-trips
exactly, and every malformed file is one TrajectoryFileError naming the field, the value
and the accepted range."""
from __future__ import annotations

import math

import numpy as np
import pytest
import yaml

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.plan_request import PlanRequest, plan
from flexarm_nodes.offline.trajectory_file import (
    FORMAT,
    TrajectoryFileError,
    controller_limits,
    dumps,
    load,
    save,
)


@pytest.fixture(scope='module')
def piezo():
    return build_plant('piezo_link')


@pytest.fixture(scope='module')
def quintic_plan(piezo):
    return plan(PlanRequest('quintic', 'piezo_link', (0.0,), (1.5708,), 0.5), piezo)


@pytest.fixture(scope='module')
def shaped_plan(piezo):
    return plan(PlanRequest('shaped', 'piezo_link', (0.0,), (1.0,), 0.5), piezo)


def test_controller_limits_are_the_robot_ones_and_the_default_acceleration(piezo):
    L = controller_limits(piezo)
    assert (L.position_min[0], L.position_max[0]) == (-3.0, 3.0)
    assert L.velocity_max[0] == 10.5 and L.acceleration_max[0] == 80.0


@pytest.mark.parametrize('which', ['quintic_plan', 'shaped_plan'])
def test_save_then_load_gives_the_same_plan(which, request, tmp_path, piezo):
    p = request.getfixturevalue(which)
    path = save(tmp_path / 'move.yaml', p, piezo)
    back = load(path, piezo)
    assert (back.robot, back.method, back.shaper) == (p.robot, p.method, p.shaper)
    for field in ('times', 'positions', 'velocities', 'accelerations'):
        np.testing.assert_array_equal(getattr(back.trajectory, field),
                                      getattr(p.trajectory, field))   # repr: exact
    doc = yaml.safe_load(path.read_text())
    assert doc['format'] == FORMAT and doc['version'] == 1
    assert doc['duration'] == p.duration
    assert doc['trajectory']['joint_names'] == ['hub']
    assert set(doc['trajectory']['points'][0]) == {'time_from_start', 'positions',
                                                   'velocities', 'accelerations'}


def test_the_shaper_header_names_kind_modes_and_added_time(shaped_plan):
    doc = yaml.safe_load(dumps(shaped_plan))
    s = doc['shaper']
    assert s['kind'] == 'ZVD*ZVD*ZVD' and s['impulses'] == 27
    assert s['modes'][0]['frequency_hz'] == pytest.approx(3.894, abs=1e-3)
    assert s['modes'][0]['damping_ratio'] == pytest.approx(0.023)
    assert s['added_time'] == pytest.approx(doc['duration'] - 0.5, abs=1e-12)


def test_save_refuses_to_overwrite(tmp_path, quintic_plan, piezo):
    path = save(tmp_path / 'a.yaml', quintic_plan, piezo)
    with pytest.raises(TrajectoryFileError, match='already exists'):
        save(path, quintic_plan, piezo)
    save(path, quintic_plan, piezo, overwrite=True)


def _doc(p):
    return yaml.safe_load(dumps(p))


def _edit_point(k, key, j, value):
    def edit(d):
        d['trajectory']['points'][k][key][j] = value
    return edit


def _set(path_keys, value):
    def edit(d):
        node = d
        for key in path_keys[:-1]:
            node = node[key]
        node[path_keys[-1]] = value
    return edit


def _times_swapped(d):
    pts = d['trajectory']['points']
    pts[3]['time_from_start'], pts[4]['time_from_start'] = (pts[4]['time_from_start'],
                                                            pts[3]['time_from_start'])


def _drop_joint(d):
    for p in d['trajectory']['points']:
        for key in ('positions', 'velocities', 'accelerations'):
            p[key] = p[key] + [0.0]


MALFORMED = [
    ('not a mapping', lambda d: d.clear() or d.update({'x': 1}), "format = None: expected "
     "'flexarm-trajectory'"),
    ('format', _set(['format'], 'csv'), "format = 'csv': expected 'flexarm-trajectory'"),
    ('version', _set(['version'], 7), 'version = 7: expected one of 1'),
    ('method', _set(['method'], 'spline'), "method = 'spline': expected one of quintic, ga, "
     'shaped'),
    ('shaped without shaper', _set(['method'], 'shaped'), 'method shaped needs a shaper'),
    ('robot', _set(['robot'], 'no_such_robot'), "robot 'no_such_robot'"),
    ('duration', _set(['duration'], 0.7), 'duration = 0.7 s: expected the last '
     'time_from_start, 0.5 s'),
    ('joint names', _set(['trajectory', 'joint_names'], ['shoulder']),
     "trajectory.joint_names = ['shoulder']: other names; the robot has ['hub']"),
    ('joint count', _set(['trajectory', 'joint_names'], ['hub', 'elbow']),
     "trajectory.joint_names = ['hub', 'elbow']: 2 joints; the robot has ['hub']"),
    ('values per point', _drop_joint, 'trajectory.points[0].positions = [0.0, 0.0]: '
     'expected a list of 1 numbers (one per joint), got 2'),
    ('non-finite', _edit_point(5, 'positions', 0, math.nan),
     'trajectory.points[5].positions[0] = nan: expected a finite value'),
    ('not a number', _edit_point(5, 'velocities', 0, 'fast'),
     "trajectory.points[5].velocities[0] = 'fast': expected a number"),
    ('non-monotonic', _times_swapped, 'trajectory.points[4].time_from_start = 0.03 s: '
     'expected > 0.04 s (times must increase strictly)'),
    ('first time', _set(['trajectory', 'points', 0, 'time_from_start'], -0.01),
     'trajectory.points[0].time_from_start = -0.01 s: expected 0'),
    ('position limit', _edit_point(25, 'positions', 0, 3.5),
     'trajectory.points[25].positions[0] = 3.5 rad (joint hub): outside its limits [-3, 3] '
     'rad'),
    ('velocity limit', _edit_point(25, 'velocities', 0, -11.0),
     'trajectory.points[25].velocities[0] = -11 rad/s (joint hub): outside its limits '
     '[-10.5, 10.5] rad/s'),
    ('acceleration limit', _edit_point(10, 'accelerations', 0, 95.0),
     'trajectory.points[10].accelerations[0] = 95 rad/s² (joint hub): outside its limits '
     '[-80, 80] rad/s²'),
    ('start at rest', _edit_point(0, 'velocities', 0, 0.2),
     'trajectory.points[0].velocities[0] = 0.2 rad/s: the first point must be at rest'),
    ('end at rest', _edit_point(50, 'accelerations', 0, -1.0),
     'trajectory.points[50].accelerations[0] = -1 rad/s²: the last point must be at rest'),
    ('one point', _set(['trajectory', 'points'], []), 'trajectory.points: 0: expected a list '
     'of 2 .. 100000 points'),
]


@pytest.mark.parametrize('edit,message', [m[1:] for m in MALFORMED],
                         ids=[m[0] for m in MALFORMED])
def test_malformed_files_are_one_line_naming_field_value_and_range(edit, message, tmp_path,
                                                                   quintic_plan):
    d = _doc(quintic_plan)
    edit(d)
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(d, sort_keys=False))
    with pytest.raises(TrajectoryFileError) as err:
        load(path)
    text = str(err.value)
    assert '\n' not in text and text.startswith(str(path))
    assert message in text


def test_not_yaml_missing_and_binary_files(tmp_path):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('format: [unclosed\n')
    with pytest.raises(TrajectoryFileError, match=r'bad.yaml: not valid YAML \(line 2\)'):
        load(bad)
    with pytest.raises(TrajectoryFileError, match='No such file or directory'):
        load(tmp_path / 'missing.yaml')
    binary = tmp_path / 'bin.yaml'
    binary.write_bytes(b'\xff\xfe\x00\x01')
    with pytest.raises(TrajectoryFileError, match='not a text file'):
        load(binary)


def test_a_truncated_file_names_what_is_missing(tmp_path, quintic_plan):
    text = dumps(quintic_plan)
    path = tmp_path / 'cut.yaml'
    path.write_text(text[:text.index('trajectory:')])
    with pytest.raises(TrajectoryFileError, match='trajectory = None: expected a mapping'):
        load(path)
