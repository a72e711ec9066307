"""`flexarm plan line` and `flexarm plan collocation`: a straight Cartesian line of the
flange through IK (offline/cartesian_line.py) and the Chebyshev-collocation re-plan of any
rest-to-rest trajectory (planning/collocation.py), both as trajectory files
(docs/collocation.md).

The collocation's limits at the nodes are those velocity_controller enforces
(trajectory_file.controller_limits), which the written file is validated against. The
dynamics (eq. 18) are the robot's rigid link model with the rotor inertias as armature, or
those of another robot file with the same joints (`model`), e.g. one whose link
parameters were identified.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.offline.cartesian_line import plan_line
from flexarm_nodes.offline.trajectory_file import PlannedTrajectory, controller_limits
from flexarm_nodes.planning.casadi_dynamics import RigidDynamics
from flexarm_nodes.planning.collocation import (
    CollocationResult,
    CollocationSettings,
    NodeLimits,
    optimise,
)

DEFAULT_FRAME = 'flange_tip'


def _require_model(plant) -> None:
    from flexarm_nodes.models.elastic_joint_plant import ElasticJointPlant

    if not isinstance(plant, ElasticJointPlant):
        raise ConfigError(f'robot {plant.name}: no rigid link model for IK/collocation (only '
                          'elastic-joint serial arms such as ind6)')


def _frame(plant, frame: str) -> str:
    _require_model(plant)
    if not plant.model.existFrame(frame):
        raise ConfigError(f'--frame {frame}: not a frame of {plant.name}')
    return frame


def plan_line_move(plant, robot: str, q_start: Sequence[float], point_mm: Sequence[float],
                   speed_mm_s: float, ramp: float, dt: float,
                   frame: str = DEFAULT_FRAME) -> PlannedTrajectory:
    """The line from the flange at q_start [rad] to `point_mm` [mm] (world) at
    `speed_mm_s` with cosine ramps of `ramp` s, every ~dt s (CartesianLineError, one line,
    for an impossible line)."""
    frame = _frame(plant, frame)
    q = np.asarray(q_start, dtype=float)
    if q.size != plant.n_joints or not np.all(np.isfinite(q)):
        raise ConfigError(f'--from: {q.size} values, expected {plant.n_joints} finite joint '
                          f'positions [rad] ({", ".join(plant.joint_names)})')
    line = plan_line(plant.model, plant.joint_names, frame, q,
                     np.asarray(point_mm, dtype=float) * 1e-3, speed_mm_s * 1e-3, ramp, dt)
    return PlannedTrajectory(robot, 'line', line.trajectory)


def dynamics_source(plant, model_path: str = ''):
    """The NLP's dynamics: `plant`'s rigid link model with its rotor inertias as armature; or,
    with `model_path`, an identified model file (`flexarm identify-dynamics`: a consistent
    one as its physical link inertias and rotors, friction left out; an OLS one as its
    base-parameter torques, friction included, through a numeric callback) or the rigid model
    of another robot file with the same joints."""
    if model_path and _is_identified(model_path):
        return _identified_source(plant, model_path)
    src = plant
    if model_path:
        from flexarm_nodes.models.registry import build_plant

        try:
            src = build_plant(model_path)
        except ConfigError as err:
            raise ConfigError(f'--model {model_path}: {err}') from None
        if tuple(src.joint_names) != tuple(plant.joint_names):
            raise ConfigError(f'--model {model_path}: joints {list(src.joint_names)}, '
                              f'expected {list(plant.joint_names)}')
    _require_model(src)
    return RigidDynamics(src.model, _rotors(src), name=f'rigid ({src.name})')


def _rotors(plant):
    from flexarm_nodes.models.elastic_joint_plant import ElasticJointPlant

    return plant.dyn.B if isinstance(plant, ElasticJointPlant) else None


def _is_identified(path: str) -> bool:
    """Is `path` an identified-dynamics file (its `format` key), not a robot file?"""
    import yaml

    from flexarm_nodes.identification.identified_model import FORMAT

    try:
        doc = yaml.safe_load(Path(path).read_text())
    except (OSError, yaml.YAMLError):
        return False                    # a robot name, or reported by the robot loader
    return isinstance(doc, dict) and doc.get('format') == FORMAT


def _identified_source(plant, path: str):
    from flexarm_nodes.identification import identified_model as im
    from flexarm_nodes.planning.casadi_dynamics import NumericDynamics

    try:
        ident = im.load(path)
    except ConfigError as err:
        raise ConfigError(f'--model {path}: {err}') from None
    if tuple(ident.joint_names) != tuple(plant.joint_names):
        raise ConfigError(f'--model {path}: joints {list(ident.joint_names)}, expected '
                          f'{list(plant.joint_names)}')
    if ident.delta is not None:
        m = im.physical_model(ident)
        return RigidDynamics(m, m.armature, name=f'identified {ident.method} ({path})')
    return NumericDynamics(im.InverseDynamics(ident), plant.n_joints,
                           name=f'identified {ident.method} ({path})')


def plan_collocation_move(plant, original: PlannedTrajectory,
                          settings: CollocationSettings, model_path: str = ''
                          ) -> tuple[PlannedTrajectory, CollocationResult]:
    """Re-plan `original` by collocation. A solve that fails is a ConfigError naming IPOPT's
    status (nothing is written); 'max_iter' uses the last iterate, as the paper does."""
    _frame(plant, settings.frame)
    L = controller_limits(plant)
    res = optimise(original.trajectory, dynamics_source(plant, model_path), plant.model,
                   NodeLimits(plant.position_limits, L.velocity_max, L.acceleration_max),
                   settings)
    if res.status == 'failed':
        raise ConfigError(f'collocation: IPOPT {res.message} after {res.iterations} '
                          f'iterations with N = {settings.n_intervals}; try a larger --nodes, '
                          'a larger --path-tolerance or a smoother original (longer ramps)')
    return PlannedTrajectory(original.robot, 'collocation', res.trajectory), res
