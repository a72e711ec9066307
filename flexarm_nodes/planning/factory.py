"""Build a planner (and its goal session) for a robot: chain, joint names, metric."""
from __future__ import annotations

from flexarm_nodes.planning.mpc import MpcPlanner
from flexarm_nodes.planning.session import PlannerSession
from flexarm_nodes.planning.settings import MpcSettings


def robot_model(robot: str):
    """(joint names, chain, plant or None) for a robot name/path; tudora3 falls back to the
    reference chain when its plant cannot be built here."""
    from flexarm_nodes.planning.reference import tudora3_reference_chain

    try:
        from flexarm_nodes.models.registry import build_plant

        plant = build_plant(robot)
    except Exception:
        if robot != 'tudora3':
            raise
        chain = tudora3_reference_chain()
        return chain.actuated, chain, None
    chain = plant.kinematics()
    return tuple(plant.joint_names), chain, plant


def build_planner(robot: str, settings: MpcSettings) -> tuple[MpcPlanner, tuple[str, ...]]:
    """A set-up planner for `robot` and its joint names."""
    names, chain, plant = robot_model(robot)
    if len(names) != settings.n:
        from flexarm_nodes.planning.errors import PlanningConfigError

        raise PlanningConfigError(
            f'robot {robot!r} has {len(names)} joints but x_min/x_max give {settings.n}; '
            'set x_min and x_max (one value per joint)')
    c_C = None
    if settings.metric == 'model':
        from flexarm_nodes.planning.errors import PlanningConfigError
        from flexarm_nodes.planning.model_metric import ModelMetric

        if plant is None:
            raise PlanningConfigError(f'metric model needs the plant of {robot!r}')
        c_C = ModelMetric.from_plant(plant, settings).function()
    return MpcPlanner(settings, chain, c_C).setup(), tuple(names)


def build_session(robot: str, settings_kw: dict, reach_tolerance: float,
                  deadline: float, quiet_until_goal: bool = False) -> PlannerSession:
    """Planner + goal session for the node."""
    planner, names = build_planner(robot, MpcSettings(**settings_kw))
    return PlannerSession(planner, names, reach_tolerance, deadline,
                          quiet_until_goal=quiet_until_goal)
