"""Planned trajectory files: what `flexarm plan` writes and `flexarm execute` sends
(docs/offline.md, "Trajectory files").

A file is YAML, SI units (rad, rad/s, rad/s², s):

    format: flexarm-trajectory
    version: 1
    robot: piezo_link            # a shipped robot name or a robot YAML path
    method: quintic              # quintic | ga | shaped | line | collocation | excitation
    duration: 0.5                # s: time_from_start of the last point
    shaper: null                 # method shaped: {kind, modes: [{frequency_hz, damping_ratio}],
                                 #                 added_time [s], impulses}
    trajectory:                  # a trajectory_msgs/JointTrajectory
      joint_names: [hub]
      points:
        - {time_from_start: 0.0, positions: [0.0], velocities: [0.0], accelerations: [0.0]}
        - ...

Loading validates everything before anything can move; each failure is one
:class:`TrajectoryFileError` line naming the field, the bad value and the accepted range:
format and version, the robot, joint count and names (the robot's, in its order), finite
values, times starting at 0 and strictly increasing, `duration` = the last time, every point
inside the limits velocity_controller enforces by default (:func:`controller_limits`: the
robot's position and velocity limits, the controller's acceleration limit), and rest at
both ends (velocities and accelerations 0 at the first and last point).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.limits import JointLimits
from flexarm_nodes.errors import ConfigError

FORMAT = 'flexarm-trajectory'
VERSIONS = (1,)
METHODS = ('quintic', 'ga', 'shaped', 'line', 'collocation')   # what `flexarm plan` plans
FILE_METHODS = (*METHODS, 'excitation')       # + `flexarm identify-dynamics --excitation-out`
REST_TOLERANCE = 1e-6     # |q̇|, |q̈| at the first and last point that count as rest
LIMIT_SLACK = 1e-9        # relative: a point exactly at a limit is inside it
MAX_POINTS = 100_000


class TrajectoryFileError(ConfigError):
    """A trajectory file (or a trajectory to be written) is invalid; one line naming the
    field, the bad value and the accepted range."""


@dataclass(frozen=True)
class ShaperInfo:
    """The input shaper a trajectory was convolved with: its name (e.g. 'ZVD' or
    'ZVD*ZVD'), the modes it cancels ((f [Hz], ζ) each), the added move time [s] and the
    number of impulses."""

    kind: str
    modes: tuple[tuple[float, float], ...]
    added_time: float
    impulses: int


@dataclass(frozen=True)
class PlannedTrajectory:
    """A planned move: robot, method, the trajectory (times from 0, positions, velocities,
    accelerations) and, for a shaped move, the shaper."""

    robot: str
    method: str
    trajectory: Trajectory
    shaper: ShaperInfo | None = None

    @property
    def duration(self) -> float:
        return float(self.trajectory.times[-1])

    @property
    def start(self) -> np.ndarray:
        return np.asarray(self.trajectory.positions[0], dtype=float)

    @property
    def goal(self) -> np.ndarray:
        return np.asarray(self.trajectory.positions[-1], dtype=float)


def controller_limits(plant) -> JointLimits:
    """The joint limits velocity_controller enforces with its default settings for `plant`
    (control/cascade.py build_limits: the robot's position and velocity limits, the default
    acceleration limit)."""
    from flexarm_nodes.control.cascade import LimitSettings, build_limits

    return build_limits(plant.n_joints, LimitSettings(), plant.position_limits,
                        plant.velocity_limits)


def validate(traj: Trajectory, joint_names: Sequence[str], limits: JointLimits) -> None:
    """Raise TrajectoryFileError unless `traj` is executable as planned (module docstring)."""
    names = tuple(joint_names)
    got = tuple(traj.joint_names)
    if len(got) != len(names):
        raise TrajectoryFileError(f'trajectory.joint_names = {list(got)}: expected '
                                  f'{len(names)} joints {list(names)}')
    if got != names:
        raise TrajectoryFileError(f'trajectory.joint_names = {list(got)}: expected '
                                  f'{list(names)} (in this order)')
    t = np.asarray(traj.times, dtype=float).reshape(-1)
    n = len(names)
    if not 2 <= t.size <= MAX_POINTS:
        raise TrajectoryFileError(f'trajectory.points: {t.size} points, expected 2 .. '
                                  f'{MAX_POINTS}')
    arrays = {'positions': traj.positions, 'velocities': traj.velocities,
              'accelerations': traj.accelerations}
    for what, arr in arrays.items():
        if arr is None:
            raise TrajectoryFileError(f'trajectory.points: no {what} (every point needs '
                                      'positions, velocities and accelerations)')
        a = np.asarray(arr, dtype=float)
        if a.shape != (t.size, n):
            raise TrajectoryFileError(f'trajectory.points.{what}: shape {a.shape}, expected '
                                      f'({t.size}, {n})')
        bad = np.argwhere(~np.isfinite(a))
        if bad.size:
            k, j = bad[0]
            raise TrajectoryFileError(f'trajectory.points[{k}].{what}[{j}] = {a[k, j]}: '
                                      'expected a finite value')
    if not np.all(np.isfinite(t)):
        k = int(np.flatnonzero(~np.isfinite(t))[0])
        raise TrajectoryFileError(f'trajectory.points[{k}].time_from_start = {t[k]}: '
                                  'expected a finite value')
    if t[0] != 0.0:
        raise TrajectoryFileError(f'trajectory.points[0].time_from_start = {t[0]:g} s: '
                                  'expected 0')
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise TrajectoryFileError(f'trajectory.points[{k}].time_from_start = {t[k]:g} s: '
                                  f'expected > {t[k - 1]:g} s (times must increase strictly)')
    P = np.asarray(traj.positions, float)
    V = np.asarray(traj.velocities, float)
    A = np.asarray(traj.accelerations, float)
    L = limits
    for j, name in enumerate(names):
        lo, hi = L.position_min[j], L.position_max[j]
        _inside(P[:, j], lo, hi, 'positions', j, name, 'rad')
        _inside(V[:, j], -L.velocity_max[j], L.velocity_max[j], 'velocities', j, name, 'rad/s')
        _inside(A[:, j], -L.acceleration_max[j], L.acceleration_max[j], 'accelerations', j,
                name, 'rad/s²')
    for k, where in ((0, 'first'), (t.size - 1, 'last')):
        for what, arr, unit in (('velocities', V, 'rad/s'), ('accelerations', A, 'rad/s²')):
            j = int(np.argmax(np.abs(arr[k])))
            if abs(arr[k, j]) > REST_TOLERANCE:
                raise TrajectoryFileError(
                    f'trajectory.points[{k}].{what}[{j}] = {arr[k, j]:.6g} {unit}: the '
                    f'{where} point must be at rest (|value| <= {REST_TOLERANCE:g})')


def _inside(x: np.ndarray, lo: float, hi: float, what: str, j: int, name: str,
            unit: str) -> None:
    slack = LIMIT_SLACK * max(1.0, abs(lo) if math.isfinite(lo) else 1.0,
                              abs(hi) if math.isfinite(hi) else 1.0)
    out = np.flatnonzero((x < lo - slack) | (x > hi + slack))
    if out.size:
        k = int(out[0])
        raise TrajectoryFileError(f'trajectory.points[{k}].{what}[{j}] = {x[k]:.6g} {unit} '
                                  f'(joint {name}): outside its limits [{lo:g}, {hi:g}] '
                                  f'{unit}')


# ------------------------------------------------------------------ writing
def dumps(plan: PlannedTrajectory) -> str:
    """The YAML text of `plan` (floats written with repr: loading gives the same values)."""
    tr = plan.trajectory
    head = {'format': FORMAT, 'version': VERSIONS[-1], 'robot': plan.robot,
            'method': plan.method, 'duration': plan.duration}
    s = plan.shaper
    head['shaper'] = None if s is None else {
        'kind': s.kind, 'added_time': float(s.added_time), 'impulses': int(s.impulses),
        'modes': [{'frequency_hz': float(f), 'damping_ratio': float(z)} for f, z in s.modes]}
    names = yaml.safe_dump(list(tr.joint_names), default_flow_style=True).strip()
    lines = ['# flexarm trajectory file (docs/offline.md); SI units: s, rad, rad/s, rad/s²',
             yaml.safe_dump(head, sort_keys=False, default_flow_style=False).rstrip(),
             'trajectory:', f'  joint_names: {names}', '  points:']

    def row(v) -> str:
        return '[' + ', '.join(repr(float(x)) for x in v) + ']'

    for k, t in enumerate(np.asarray(tr.times, float)):
        lines.append(f'    - {{time_from_start: {float(t)!r}, positions: '
                     f'{row(tr.positions[k])}, velocities: {row(tr.velocities[k])}, '
                     f'accelerations: {row(tr.accelerations[k])}}}')
    return '\n'.join(lines) + '\n'


def save(path: str | Path, plan: PlannedTrajectory, plant=None, overwrite: bool = False
         ) -> Path:
    """Validate `plan` (against `plant`, default the robot's) and write it to `path`.
    Raises TrajectoryFileError for an invalid plan or an existing file (unless
    `overwrite`); ConfigError for an unknown robot."""
    path = Path(path)
    if path.exists() and not overwrite:
        raise TrajectoryFileError(f'{path}: already exists (--force overwrites it)')
    plant = plant if plant is not None else _plant(plan.robot)
    check_method(plan.method)
    validate(plan.trajectory, plant.joint_names, controller_limits(plant))
    try:
        path.write_text(dumps(plan))
    except OSError as err:
        raise TrajectoryFileError(f'{path}: {err.strerror or err}') from err
    return path


# ------------------------------------------------------------------ reading
def check_method(method) -> str:
    if method not in FILE_METHODS:
        raise TrajectoryFileError(f'method = {method!r}: expected one of '
                                  + ', '.join(FILE_METHODS))
    return method


def _plant(robot: str):
    from flexarm_nodes.models.registry import build_plant

    return build_plant(robot)


def _number(value, field: str, low: float, high: float, unit: str = '') -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or not low <= value <= high:
        u = f' {unit}' if unit else ''
        raise TrajectoryFileError(f'{field} = {value!r}: expected a number in [{low:g}, '
                                  f'{high:g}]{u}')
    return float(value)


def _vector(value, field: str, n: int) -> list[float]:
    if not isinstance(value, list) or len(value) != n:
        count = len(value) if isinstance(value, list) else 'not a list'
        raise TrajectoryFileError(f'{field} = {value!r}: expected a list of {n} numbers '
                                  f'(one per joint), got {count}')
    out = []
    for j, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise TrajectoryFileError(f'{field}[{j}] = {v!r}: expected a number')
        out.append(float(v))
    return out


def _shaper(doc) -> ShaperInfo | None:
    if doc is None:
        return None
    if not isinstance(doc, dict):
        raise TrajectoryFileError(f'shaper = {doc!r}: expected null or a mapping with kind, '
                                  'modes, added_time, impulses')
    kind = doc.get('kind')
    if not isinstance(kind, str) or not kind:
        raise TrajectoryFileError(f'shaper.kind = {kind!r}: expected a shaper name such as '
                                  'ZVD')
    modes = doc.get('modes')
    if not isinstance(modes, list) or not modes:
        raise TrajectoryFileError(f'shaper.modes = {modes!r}: expected a non-empty list of '
                                  '{frequency_hz, damping_ratio}')
    pairs = []
    for i, m in enumerate(modes):
        if not isinstance(m, dict):
            raise TrajectoryFileError(f'shaper.modes[{i}] = {m!r}: expected a mapping')
        pairs.append((_number(m.get('frequency_hz'), f'shaper.modes[{i}].frequency_hz',
                              1e-3, 1e4, 'Hz'),
                      _number(m.get('damping_ratio'), f'shaper.modes[{i}].damping_ratio',
                              0.0, 0.99)))
    added = _number(doc.get('added_time'), 'shaper.added_time', 0.0, 600.0, 's')
    imp = doc.get('impulses')
    if isinstance(imp, bool) or not isinstance(imp, int) or imp < 1:
        raise TrajectoryFileError(f'shaper.impulses = {imp!r}: expected an integer >= 1')
    return ShaperInfo(kind, tuple(pairs), added, imp)


def parse(doc, where: str = 'trajectory file', plant=None) -> PlannedTrajectory:
    """A PlannedTrajectory from a loaded YAML document, validated (module docstring).
    `plant` (default: built from the document's robot) gives joint names and limits."""
    def fail(err: ConfigError):
        raise TrajectoryFileError(f'{where}: {err}') from None

    try:
        if not isinstance(doc, dict):
            raise TrajectoryFileError(f'expected a mapping with format: {FORMAT}, got '
                                      f'{type(doc).__name__}')
        if doc.get('format') != FORMAT:
            raise TrajectoryFileError(f'format = {doc.get("format")!r}: expected {FORMAT!r}')
        if doc.get('version') not in VERSIONS:
            raise TrajectoryFileError(f'version = {doc.get("version")!r}: expected one of '
                                      + ', '.join(map(str, VERSIONS)))
        robot = doc.get('robot')
        if not isinstance(robot, str) or not robot:
            raise TrajectoryFileError(f'robot = {robot!r}: expected a robot name or file')
        method = check_method(doc.get('method'))
        shaper = _shaper(doc.get('shaper'))
        if (method == 'shaped') != (shaper is not None):
            raise TrajectoryFileError(f'shaper = {doc.get("shaper")!r}: method {method} '
                                      + ('needs a shaper' if method == 'shaped'
                                         else 'has none (null)'))
        duration = _number(doc.get('duration'), 'duration', 1e-3, 3600.0, 's')
        body = doc.get('trajectory')
        if not isinstance(body, dict):
            raise TrajectoryFileError(f'trajectory = {body!r}: expected a mapping with '
                                      'joint_names and points')
    except TrajectoryFileError as err:
        fail(err)
    try:
        plant = plant if plant is not None else _plant(robot)
    except ConfigError as err:
        raise TrajectoryFileError(f'{where}: robot {robot!r}: {err}') from None
    try:
        traj = _trajectory(body, plant.joint_names)
        validate(traj, plant.joint_names, controller_limits(plant))
        if abs(traj.times[-1] - duration) > 1e-6 * max(1.0, duration):
            raise TrajectoryFileError(f'duration = {duration:g} s: expected the last '
                                      f'time_from_start, {traj.times[-1]:g} s')
    except TrajectoryFileError as err:
        fail(err)
    return PlannedTrajectory(robot, method, traj, shaper)


def _trajectory(body: dict, expected: Sequence[str]) -> Trajectory:
    names = body.get('joint_names')
    if not isinstance(names, list) or not all(isinstance(x, str) for x in names):
        raise TrajectoryFileError(f'trajectory.joint_names = {names!r}: expected a list of '
                                  f'joint names {list(expected)}')
    if tuple(names) != tuple(expected):
        what = f'{len(names)} joints' if len(names) != len(expected) else 'other names'
        raise TrajectoryFileError(f'trajectory.joint_names = {names}: {what}; the robot '
                                  f'has {list(expected)}')
    points = body.get('points')
    if not isinstance(points, list) or not 2 <= len(points) <= MAX_POINTS:
        count = len(points) if isinstance(points, list) else repr(points)
        raise TrajectoryFileError(f'trajectory.points: {count}: expected a list of 2 .. '
                                  f'{MAX_POINTS} points')
    n = len(names)
    t, cols = [], {'positions': [], 'velocities': [], 'accelerations': []}
    for k, p in enumerate(points):
        if not isinstance(p, dict):
            raise TrajectoryFileError(f'trajectory.points[{k}] = {p!r}: expected a mapping')
        tk = p.get('time_from_start')
        if isinstance(tk, bool) or not isinstance(tk, (int, float)):
            raise TrajectoryFileError(f'trajectory.points[{k}].time_from_start = {tk!r}: '
                                      'expected a number of seconds')
        t.append(float(tk))
        for key, rows in cols.items():
            rows.append(_vector(p.get(key), f'trajectory.points[{k}].{key}', n))
    return Trajectory(tuple(names), np.array(t), np.array(cols['positions']),
                      np.array(cols['velocities']), np.array(cols['accelerations']))


def load(path: str | Path, plant=None) -> PlannedTrajectory:
    """Read and validate the file at `path` (module docstring); TrajectoryFileError (one
    line starting with the path) when it is missing, not YAML or invalid."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise TrajectoryFileError(f'{path}: {err.strerror or err}') from err
    except UnicodeDecodeError as err:
        raise TrajectoryFileError(f'{path}: not a text file') from err
    loader = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)
    try:
        doc = yaml.load(text, Loader=loader)  # noqa: S506 - a safe loader
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        line = f' (line {mark.line + 1})' if mark is not None else ''
        raise TrajectoryFileError(f'{path}: not valid YAML{line}') from err
    return parse(doc, str(path), plant)
