"""The identified-dynamics file `flexarm identify-dynamics` writes and the planners read.

YAML, SI units (docs/identification.md, "The model file"):

    format: flexarm-dynamics
    version: 1
    robot: ind6                   # kinematics (joint frames) come from this robot file
    method: consistent            # ols | consistent
    friction: true                # eq. 3 friction columns identified
    angles: motor                 # q is the motor angle θ (rigid approximation)
    joint_names: [joint1, …]
    thresholds: {stick_speed: [...], regime2_speed: [... | null]}   # rad/s; null = one regime
    base: {joint2.mcx: 1.23, …}   # β: base parameter named by its leading full parameter
    links:                        # consistent only: the physical parameters per joint
      joint1: {mass: …, com: [x, y, z], inertia: [Ixx, Ixy, Iyy, Ixz, Iyz, Izz], rotor: …,
               friction: {coulomb: [Fc1, Fc2], viscous: [Fv1, Fv2]}}
    fit: {samples: N, residual_rms: …}

τ = W_b(q, q̇, q̈) β (regressor.RigidRegressor; the inertia about the joint frame's origin,
pinocchio's convention). Loading validates every field and fails with one
IdentificationError line naming it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import yaml

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.regressor import FrictionThresholds, RigidRegressor

FORMAT = 'flexarm-dynamics'
VERSIONS = (1,)
METHODS = ('ols', 'consistent')


@dataclass(frozen=True)
class IdentifiedModel:
    """An identified rigid model: robot (kinematics), method, friction flag, joint names,
    friction thresholds, the base parameters (names and values), the full parameter vector
    δ when physically consistent (None for OLS) and fit facts."""

    robot: str
    method: str
    friction: bool
    joint_names: tuple[str, ...]
    thresholds: FrictionThresholds
    base_names: tuple[str, ...]
    beta: np.ndarray
    delta: np.ndarray | None = None
    samples: int = 0
    residual_rms: float = float('nan')

    def regressor(self, model=None) -> RigidRegressor:
        """The RigidRegressor on the robot's kinematics (`model`: a pinocchio model to use
        instead of building the robot's)."""
        if model is None:
            from flexarm_nodes.identification.robot_model import robot_truth
            from flexarm_nodes.models.registry import build_plant

            model = robot_truth(build_plant(self.robot)).model
        return RigidRegressor(model, self.thresholds, friction=self.friction)


class InverseDynamics:
    """τ(q, q̇, q̈) = W_b β of a loaded model; build once, call per sample or batch."""

    def __init__(self, ident: IdentifiedModel, model=None) -> None:
        self.ident = ident
        self.reg = ident.regressor(model)
        index = {name: i for i, name in enumerate(self.reg.names)}
        missing = [b for b in ident.base_names if b not in index]
        if missing:
            raise IdentificationError(f'base: {missing[0]!r}: not a parameter of robot '
                                      f'{ident.robot!r} (expected names like '
                                      f'{self.reg.names[1]!r})')
        self.columns = np.array([index[b] for b in ident.base_names], dtype=int)
        self.n = self.reg.n

    def __call__(self, q, qd, qdd) -> np.ndarray:
        """τ [N·m] for one sample (n,) or a batch (N, n) (same shape as q)."""
        q = np.asarray(q, dtype=float)
        single = q.ndim == 1
        W = self.reg.stack(np.atleast_2d(q), np.atleast_2d(qd), np.atleast_2d(qdd))
        tau = (W[:, self.columns] @ self.ident.beta).reshape(-1, self.n)
        return tau[0] if single else tau


def physical_model(ident: IdentifiedModel, model=None):
    """A copy of the robot's pinocchio model carrying the identified link inertias and the
    rotors as armature (consistent files only: they are physical), so that
    pin.rnea(m, d, q, q̇, q̈) + friction(q̇) is the identified torque (pinocchio's RNEA adds
    armature · q̈) and ABA/CRBA work on it too. IdentificationError for an OLS file."""
    import pinocchio as pin

    if ident.delta is None:
        raise IdentificationError(f'method {ident.method}: only a consistent file has '
                                  'physical link parameters (an OLS file has base '
                                  'parameters only)')
    base = ident.regressor(model).model
    m = pin.Model(base)
    n = m.nv
    for k in range(n):
        m.inertias[k + 1] = pin.Inertia.FromDynamicParameters(ident.delta[10 * k:10 * k + 10])
    m.armature = np.asarray(ident.delta[10 * n:11 * n], dtype=float).copy()
    return m


def inverse_dynamics(path: str | Path):
    """τ(q, q̇, q̈) of the model file at `path` (a callable InverseDynamics)."""
    return InverseDynamics(load(path))


# ------------------------------------------------------------------ writing
def _speeds(v: np.ndarray) -> list:
    return [None if not math.isfinite(x) else float(x) for x in v]


def to_yaml(ident: IdentifiedModel) -> dict:
    doc = {'format': FORMAT, 'version': VERSIONS[-1], 'robot': ident.robot,
           'method': ident.method, 'friction': bool(ident.friction), 'angles': 'motor',
           'joint_names': list(ident.joint_names),
           'thresholds': {'stick_speed': _speeds(ident.thresholds.stick_speed),
                          'regime2_speed': _speeds(ident.thresholds.regime2_speed)},
           'base': {name: float(v) for name, v in zip(ident.base_names, ident.beta)}}
    if ident.delta is not None:
        n, d = len(ident.joint_names), ident.delta
        links = {}
        for k, name in enumerate(ident.joint_names):
            p = d[10 * k:10 * k + 10]
            m = float(p[0])
            entry = {'mass': m, 'com': [float(x / m) for x in p[1:4]] if m > 0 else
                     [0.0, 0.0, 0.0], 'inertia': [float(x) for x in p[4:10]],
                     'rotor': float(d[10 * n + k])}
            if ident.friction:
                f = d[11 * n + 4 * k:11 * n + 4 * k + 4]
                entry['friction'] = {'coulomb': [float(f[0]), float(f[2])],
                                     'viscous': [float(f[1]), float(f[3])]}
            links[name] = entry
        doc['links'] = links
    doc['fit'] = {'samples': int(ident.samples), 'residual_rms': float(ident.residual_rms)}
    return doc


def save(path: str | Path, ident: IdentifiedModel) -> Path:
    """Write `ident` to `path` (IdentificationError on an OS error)."""
    path = Path(path)
    text = '# flexarm identified dynamics (docs/identification.md); SI units\n' + \
        yaml.safe_dump(to_yaml(ident), sort_keys=False)
    try:
        path.write_text(text)
    except OSError as err:
        raise IdentificationError(f'{path}: {err.strerror or err}') from err
    return path


# ------------------------------------------------------------------ reading
def _fail(field: str, value, expected: str):
    raise IdentificationError(f'{field} = {value!r}: expected {expected}')


def _finite(value, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or \
            not math.isfinite(value):
        _fail(field, value, 'a finite number')
    return float(value)


def _list(value, field: str, n: int, allow_null: bool = False) -> np.ndarray:
    if not isinstance(value, list) or len(value) != n:
        _fail(field, value, f'a list of {n} numbers')
    out = []
    for i, v in enumerate(value):
        if v is None and allow_null:
            out.append(float('inf'))
        else:
            out.append(_finite(v, f'{field}[{i}]'))
    return np.array(out)


def _links(doc, names: tuple[str, ...], friction: bool) -> np.ndarray:
    if not isinstance(doc, dict) or set(doc) != set(names):
        _fail('links', doc if not isinstance(doc, dict) else sorted(doc),
              f'a mapping with one entry per joint {list(names)}')
    inertial, rotor, fric = [], [], []
    for name in names:
        e = doc[name]
        if not isinstance(e, dict):
            _fail(f'links.{name}', e, 'a mapping with mass, com, inertia, rotor')
        m = _finite(e.get('mass'), f'links.{name}.mass')
        c = _list(e.get('com'), f'links.{name}.com', 3)
        inertial += [m, *(m * c), *_list(e.get('inertia'), f'links.{name}.inertia', 6)]
        rotor.append(_finite(e.get('rotor'), f'links.{name}.rotor'))
        if friction:
            f = e.get('friction')
            if not isinstance(f, dict):
                _fail(f'links.{name}.friction', f, 'a mapping with coulomb, viscous')
            cc = _list(f.get('coulomb'), f'links.{name}.friction.coulomb', 2)
            vv = _list(f.get('viscous'), f'links.{name}.friction.viscous', 2)
            fric += [cc[0], vv[0], cc[1], vv[1]]
    return np.array(inertial + rotor + fric)


def parse(doc, where: str = 'dynamics file') -> IdentifiedModel:
    """An IdentifiedModel from a loaded YAML document, validated (module docstring)."""
    try:
        if not isinstance(doc, dict):
            _fail('document', type(doc).__name__, f'a mapping with format: {FORMAT}')
        if doc.get('format') != FORMAT:
            _fail('format', doc.get('format'), repr(FORMAT))
        if doc.get('version') not in VERSIONS:
            _fail('version', doc.get('version'), 'one of ' + ', '.join(map(str, VERSIONS)))
        robot = doc.get('robot')
        if not isinstance(robot, str) or not robot:
            _fail('robot', robot, 'a robot name or file')
        method = doc.get('method')
        if method not in METHODS:
            _fail('method', method, 'one of ' + ', '.join(METHODS))
        friction = doc.get('friction')
        if not isinstance(friction, bool):
            _fail('friction', friction, 'true or false')
        if doc.get('angles') != 'motor':
            _fail('angles', doc.get('angles'), "'motor'")
        names = doc.get('joint_names')
        if not isinstance(names, list) or not names or \
                not all(isinstance(x, str) for x in names):
            _fail('joint_names', names, 'a list of joint names')
        n = len(names)
        th = doc.get('thresholds')
        if not isinstance(th, dict):
            _fail('thresholds', th, 'a mapping with stick_speed, regime2_speed')
        ws = _list(th.get('stick_speed'), 'thresholds.stick_speed', n)
        wl = _list(th.get('regime2_speed'), 'thresholds.regime2_speed', n, allow_null=True)
        if np.any(ws <= 0) or np.any(wl <= ws):
            _fail('thresholds', th, '0 < stick_speed < regime2_speed (null: one regime) '
                  'per joint')
        base = doc.get('base')
        if not isinstance(base, dict) or not base or \
                not all(isinstance(k, str) for k in base):
            _fail('base', base, 'a mapping of base parameter names to numbers')
        beta = np.array([_finite(v, f'base.{k}') for k, v in base.items()])
        delta = None
        if method == 'consistent':
            delta = _links(doc.get('links'), tuple(names), friction)
        elif doc.get('links') is not None:
            _fail('links', '…', 'none for method ols (only base parameters are identified)')
        fit = doc.get('fit') or {}
        samples = fit.get('samples', 0) if isinstance(fit, dict) else 0
        rms = fit.get('residual_rms', float('nan')) if isinstance(fit, dict) else float('nan')
    except IdentificationError as err:
        raise IdentificationError(f'{where}: {err}') from None
    return IdentifiedModel(robot, method, friction, tuple(names), FrictionThresholds(ws, wl),
                           tuple(base), beta, delta, int(samples) if isinstance(
                               samples, int) else 0, float(rms) if isinstance(
                               rms, (int, float)) else float('nan'))


def load(path: str | Path, check_robot: bool = True) -> IdentifiedModel:
    """Read and validate the file at `path`; with `check_robot` also that the robot exists,
    has these joints and these base parameter names. IdentificationError (one line starting
    with the path) otherwise."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as err:
        raise IdentificationError(f'{path}: {err.strerror or err}') from err
    except UnicodeDecodeError as err:
        raise IdentificationError(f'{path}: not a text file') from err
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        line = f' (line {mark.line + 1})' if mark is not None else ''
        raise IdentificationError(f'{path}: not valid YAML{line}') from err
    ident = parse(doc, str(path))
    if check_robot:
        from flexarm_nodes.models.registry import build_plant

        try:
            plant = build_plant(ident.robot)
        except ConfigError as err:
            raise IdentificationError(f'{path}: robot {ident.robot!r}: {err}') from None
        if tuple(plant.joint_names) != ident.joint_names:
            raise IdentificationError(f'{path}: joint_names = {list(ident.joint_names)}: '
                                      f'robot {ident.robot!r} has {list(plant.joint_names)}')
        from flexarm_nodes.identification.robot_model import robot_truth

        try:
            InverseDynamics(ident, robot_truth(plant).model)
        except IdentificationError as err:
            raise IdentificationError(f'{path}: {err}') from None
    return ident
