"""Errors of the planning package (builtin bases via the flexarm hierarchy)."""
from __future__ import annotations

from flexarm_nodes.errors import ConfigError, ModelError


class PlanningConfigError(ConfigError):
    """MPC settings or a robot's kinematics cannot be turned into a planner."""


class GoalRejected(ConfigError):
    """A goal configuration is invalid (length, NaN/Inf, unknown joint, outside limits).

    The message is one line naming the bad value and the accepted range.
    """


class PlannerNotReady(ModelError):
    """step() was called before setup()."""
