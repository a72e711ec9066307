"""control_msgs/action/FollowJointTrajectory converters: the goal read into a
:class:`~flexarm_msgs_py.values.TrajectoryGoal` (nothing validated: that is the controller's
job, control/trajectory_goal.py), feedback and result messages built from arrays."""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flexarm_msgs_py.convert import NS_PER_S, ns_to_stamp, seconds_to_ns
from flexarm_msgs_py.values import JointTolerance, TrajectoryGoal


def _seconds(duration) -> float:
    return duration.sec + duration.nanosec * 1e-9


def _tolerances(items) -> tuple[JointTolerance, ...]:
    return tuple(JointTolerance(str(t.name), float(t.position), float(t.velocity),
                                float(t.acceleration)) for t in items)


def read_trajectory_goal(goal) -> TrajectoryGoal:
    """The FollowJointTrajectory.Goal `goal` as a TrajectoryGoal."""
    traj = goal.trajectory
    pts = list(traj.points)
    mdof = goal.multi_dof_trajectory
    return TrajectoryGoal(
        joint_names=tuple(str(n) for n in traj.joint_names),
        times=tuple(_seconds(p.time_from_start) for p in pts),
        positions=tuple(tuple(float(x) for x in p.positions) for p in pts),
        velocities=tuple(tuple(float(x) for x in p.velocities) for p in pts),
        accelerations=tuple(tuple(float(x) for x in p.accelerations) for p in pts),
        efforts=tuple(tuple(float(x) for x in p.effort) for p in pts),
        stamp_ns=int(traj.header.stamp.sec) * NS_PER_S + int(traj.header.stamp.nanosec),
        multi_dof_joints=max(len(mdof.joint_names), 1 if mdof.points else 0),
        path_tolerance=_tolerances(goal.path_tolerance),
        goal_tolerance=_tolerances(goal.goal_tolerance),
        goal_time_tolerance=_seconds(goal.goal_time_tolerance))


def _point(t_s: float, positions=None, velocities=None, accelerations=None):
    from builtin_interfaces.msg import Duration
    from trajectory_msgs.msg import JointTrajectoryPoint

    pt = JointTrajectoryPoint()
    for name, values in (('positions', positions), ('velocities', velocities),
                         ('accelerations', accelerations)):
        if values is not None:
            setattr(pt, name, np.asarray(values, dtype=float).tolist())
    ns = max(seconds_to_ns(t_s), 0)
    pt.time_from_start = Duration(sec=ns // NS_PER_S, nanosec=ns % NS_PER_S)
    return pt


def make_trajectory_feedback(names: Sequence[str], stamp_ns: int, t_from_start: float,
                             desired: tuple, actual: tuple):
    """FollowJointTrajectory.Feedback: desired (q, q̇, q̈), actual (q, q̇) and error =
    desired − actual (positions and velocities), all at `t_from_start` of the trajectory."""
    from control_msgs.action import FollowJointTrajectory

    fb = FollowJointTrajectory.Feedback()
    fb.header.stamp = ns_to_stamp(stamp_ns)
    fb.joint_names = list(names)
    qd, vd, ad = desired
    q, v = actual
    fb.desired = _point(t_from_start, qd, vd, ad)
    fb.actual = _point(t_from_start, q, v)
    fb.error = _point(t_from_start, np.asarray(qd) - np.asarray(q),
                      np.asarray(vd) - np.asarray(v))
    return fb


def make_trajectory_result(error_code: int, error_string: str):
    """FollowJointTrajectory.Result with `error_code` (its constants) and `error_string`."""
    from control_msgs.action import FollowJointTrajectory

    res = FollowJointTrajectory.Result()
    res.error_code = int(error_code)
    res.error_string = str(error_string)
    return res
