"""Errors of the control core."""
from flexarm_nodes.errors import ConfigError, FlexarmError, ModelError


class ControlConfigError(ConfigError):
    """A controller setting is invalid; the message names it and the accepted range."""


class TrajectoryRejected(FlexarmError, ValueError):
    """A trajectory command was refused; str() is the one-line reason. Nothing moved."""


class DesignError(ModelError):
    """A controller cannot be designed for the model (e.g. Riccati equation unsolvable)."""


class GoalRejected(TrajectoryRejected):
    """A FollowJointTrajectory goal was refused: `code` is its control_msgs result code
    (control/trajectory_goal.py GoalCode), str() the one-line reason. Nothing moved."""

    def __init__(self, code: int, reason: str) -> None:
        super().__init__(reason)
        self.code = int(code)
