"""A planning request of `flexarm plan`: a rest-to-rest move from q_from to q_to in T seconds,
checked against the robot's limits before any work, planned by one of three methods
(docs/offline.md, "flexarm plan").

- quintic: q(t) = q_0 + h (10 s³ − 15 s⁴ + 6 s⁵), s = t/T, h = q_to − q_from ([OptPZT] §3).
  Peaks: |q̇| = 15 |h| / (8 T) at s = ½, |q̈| = 10 |h| / (√3 T²) at s = ½ ∓ √3/6, so the
  shortest duration inside velocity limit v and acceleration limit a is, per joint,

      T_min = max(15 |h| / (8 v), √(10 |h| / (√3 a)))

  and the move lies between its end points (positions inside the limits when both are).
- ga: [OptPZT]'s GA-optimised knot deviations added to the quintic (offline/ga_move.py,
  optimisers.py: the closed loop of velocity_controller's default PI, and optionally the
  L-type PZT feedback, simulated for each individual); piezo_link only.
- shaped: the quintic convolved with an input shaper (offline/shapers.py) for the modes of the
  linearisation at the start and goal poses, or of a `flexarm identify` document
  (offline/shaper_modes.py); it lasts T + the shaper's added time and stays inside the
  quintic's velocity and acceleration extremes (positive impulses), so the same T_min holds.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.limits import JointLimits
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.offline.optimisers import GaSettings
from flexarm_nodes.offline.trajectory_file import (
    PlannedTrajectory,
    ShaperInfo,
    controller_limits,
)

GA_ROBOTS = ('piezo_link',)
#: the methods planned here from --from/--to/--duration (line and collocation:
#: offline/plan_collocation.py)
REQUEST_METHODS = ('quintic', 'ga', 'shaped')
MAX_DURATION = 600.0     # s, KnotMove's bound


class PlanRequestError(ConfigError):
    """An impossible or malformed planning request; one line naming the value and the
    accepted range (for a too short duration: the shortest that works)."""


@dataclass(frozen=True)
class PlanRequest:
    """What `flexarm plan` was asked for. dt: sample period of the written points [s];
    shaper: ZV, ZVD, EI or 2HUMP_EI; modes_doc: a loaded `flexarm identify` document (None:
    the linearisation); ga: the GA's settings; n_knots: GA knot deviations; ga_pzt: the GA's
    simulated loop includes the L-type PZT feedback (run vibration_damping with law
    pzt_velocity to execute it as planned); ga_bandwidth_hz: its PI bandwidth (None: the
    velocity_controller's default)."""

    method: str
    robot: str
    q_from: tuple[float, ...]
    q_to: tuple[float, ...]
    duration: float
    dt: float = 0.01
    shaper: str = 'ZVD'
    vtol: float = 0.05
    modes_doc: object = None
    ga: GaSettings = field(default_factory=GaSettings)
    n_knots: int = 10
    ga_pzt: bool = False
    ga_bandwidth_hz: float | None = None


def quintic_peaks(h, duration: float) -> tuple[np.ndarray, np.ndarray]:
    """(peak |q̇|, peak |q̈|) of the quintic over h [rad] in `duration` s."""
    h = np.abs(np.asarray(h, dtype=float))
    return 15.0 * h / (8.0 * duration), 10.0 * h / (math.sqrt(3.0) * duration ** 2)


def minimum_duration(q_from, q_to, limits: JointLimits) -> float:
    """The shortest quintic duration inside the velocity and acceleration limits [s]
    (module docstring)."""
    h = np.abs(np.asarray(q_to, float) - np.asarray(q_from, float))
    t_v = 15.0 * h / (8.0 * limits.velocity_max)
    t_a = np.sqrt(10.0 * h / (math.sqrt(3.0) * limits.acceleration_max))
    return float(np.max(np.maximum(t_v, t_a)))


def quintic(names: Sequence[str], q_from, q_to, duration: float, dt: float) -> Trajectory:
    """The quintic sampled every ~dt (a whole number of intervals, last point at T)."""
    q0, h = np.asarray(q_from, float), np.asarray(q_to, float) - np.asarray(q_from, float)
    T = float(duration)
    t = np.linspace(0.0, T, max(int(math.ceil(T / dt - 1e-9)), 1) + 1)
    s = (t / T)[:, None]
    return Trajectory(tuple(names), t, q0 + h * (10 * s**3 - 15 * s**4 + 6 * s**5),
                      h * (30 * s**2 - 60 * s**3 + 30 * s**4) / T,
                      h * (60 * s - 180 * s**2 + 120 * s**3) / T**2)


def check_request(req: PlanRequest, plant) -> JointLimits:
    """Raise PlanRequestError unless `req` is possible for `plant`; returns the limits."""
    if req.method not in REQUEST_METHODS:
        raise PlanRequestError(f'method {req.method!r}: expected one of '
                               + ', '.join(REQUEST_METHODS))
    names = tuple(plant.joint_names)
    n = len(names)
    limits = controller_limits(plant)
    for what, q in (('--from', req.q_from), ('--to', req.q_to)):
        if len(q) != n:
            raise PlanRequestError(f'{what}: {len(q)} values, expected {n} for {req.robot} '
                                   f'({", ".join(names)}) [rad]')
        for j, v in enumerate(q):
            lo, hi = limits.position_min[j], limits.position_max[j]
            if not (math.isfinite(v) and lo <= v <= hi):
                raise PlanRequestError(f'{what}: {names[j]} = {v:g} rad outside its limits '
                                       f'[{lo:g}, {hi:g}] rad')
    T = req.duration
    if not (math.isfinite(T) and 0.0 < T <= MAX_DURATION):
        raise PlanRequestError(f'--duration {T:g} s: expected a value in (0, '
                               f'{MAX_DURATION:g}] s')
    if not (math.isfinite(req.dt) and 1e-4 <= req.dt <= 1.0):
        raise PlanRequestError(f'--dt {req.dt:g} s: expected a value in [0.0001, 1] s')
    t_min = minimum_duration(req.q_from, req.q_to, limits)
    if T < t_min:
        v, a = quintic_peaks(np.subtract(req.q_to, req.q_from), T)
        j = int(np.argmax(np.maximum(v / limits.velocity_max, a / limits.acceleration_max)))
        which = ('velocity', v[j], limits.velocity_max[j], 'rad/s') \
            if v[j] / limits.velocity_max[j] >= a[j] / limits.acceleration_max[j] else \
            ('acceleration', a[j], limits.acceleration_max[j], 'rad/s²')
        raise PlanRequestError(
            f'--duration {T:g} s is too short: joint {names[j]} would reach {which[0]} '
            f'{which[1]:.4g} {which[3]} (limit {which[2]:g} {which[3]}); the shortest '
            f'duration that works is {math.ceil(t_min * 1000) / 1000:.3f} s')
    if req.method == 'ga' and _robot_key(req.robot) not in GA_ROBOTS:
        raise PlanRequestError(f'method ga: only for {", ".join(GA_ROBOTS)} ([OptPZT]\'s '
                               f'single link with a PZT pair), not {req.robot}; use quintic '
                               'or shaped')
    return limits


def _robot_key(robot: str) -> str:
    from pathlib import Path

    return Path(robot).stem if robot.endswith(('.yaml', '.yml')) else robot


def plan(req: PlanRequest, plant=None,
         on_generation: Callable[[int, float, float], None] | None = None
         ) -> PlannedTrajectory:
    """Plan `req` (module docstring). `plant`: the robot's (built when None);
    `on_generation(g, best, mean)`: the GA's progress. Raises PlanRequestError (or
    ShaperError for bad shaper settings or modes) before any work when impossible."""
    if plant is None:
        from flexarm_nodes.models.registry import build_plant

        plant = build_plant(req.robot)
    check_request(req, plant)
    names = tuple(plant.joint_names)
    base = quintic(names, req.q_from, req.q_to, req.duration, req.dt)
    if req.method == 'quintic':
        return PlannedTrajectory(req.robot, 'quintic', base)
    if req.method == 'shaped':
        return _shaped(req, plant, base)
    return _ga(req, plant, names, on_generation)


def _shaped(req: PlanRequest, plant, base: Trajectory) -> PlannedTrajectory:
    from flexarm_nodes.offline.shaper_modes import (
        identified_modes,
        modes_near,
        plant_modes,
        pose_pair_modes,
        shaper_for_modes,
    )
    from flexarm_nodes.offline.shapers import apply

    if req.modes_doc is None:
        modes = pose_pair_modes(plant_modes(plant, req.q_from), plant_modes(plant, req.q_to))
    else:
        found = identified_modes(req.modes_doc)
        modes = pose_pair_modes(modes_near(found, req.q_from), modes_near(found, req.q_to))
    shaper = shaper_for_modes(req.shaper, modes, req.vtol)
    shaped = apply(shaper, base, dt=req.dt)
    info = ShaperInfo(shaper.name, tuple(shaper.modes), shaper.duration,
                      int(shaper.times.size))
    return PlannedTrajectory(req.robot, 'shaped', shaped, info)


def _ga(req: PlanRequest, plant, names, on_generation) -> PlannedTrajectory:
    from flexarm_nodes.control.cascade import PiSettings
    from flexarm_nodes.offline.batch_sim import LoopSpec
    from flexarm_nodes.offline.ga_move import FitnessSpec, MoveProblem
    from flexarm_nodes.offline.knot_move import KnotMove
    from flexarm_nodes.offline.optimisers import run_ga

    limits = controller_limits(plant)
    move = KnotMove(float(req.q_from[0]), float(req.q_to[0]), float(req.duration),
                    int(req.n_knots))
    # the loop the move will run in: velocity_controller's defaults (PI bandwidth, limits)
    bw = PiSettings().bandwidth_hz if req.ga_bandwidth_hz is None else req.ga_bandwidth_hz
    loop = LoopSpec(bandwidth_hz=float(bw), velocity_max=float(limits.velocity_max[0]),
                    acceleration_max=float(limits.acceleration_max[0]), pzt=bool(req.ga_pzt))
    problem = MoveProblem(plant, move,
                          FitnessSpec(acceleration_limit=float(limits.acceleration_max[0])),
                          loop)
    lo, hi = problem.bounds
    result = run_ga(problem.fitness, lo, hi, req.ga, seed_individuals=np.zeros((1, problem.n)),
                    on_generation=on_generation)
    points = max(int(math.ceil(req.duration / req.dt - 1e-9)), 1) + 1
    traj = problem.trajectory(result.x, joint=names[0], points=points)
    return PlannedTrajectory(req.robot, 'ga', traj)
