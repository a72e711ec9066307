"""FollowJointTrajectory goals: each validation rule gives its result code and a reason,
tolerances resolve as control_msgs/JointTolerance defines them, and the monitor ends a goal
as joint_trajectory_controller does (path violation, goal reached, goal time exceeded)."""
import math

import numpy as np
import pytest

from flexarm_msgs_py.values import JointTolerance, TrajectoryGoal
from flexarm_nodes.control.errors import GoalRejected
from flexarm_nodes.control.trajectory_goal import (
    GoalCode,
    GoalMonitor,
    Tolerances,
    TrajectoryGoalSettings,
    check_goal,
    resolve_tolerance,
)

NAMES = ('j1', 'j2', 'j3')
DEFAULTS = TrajectoryGoalSettings()
NOW = 5_000_000_000


def goal(**kw) -> TrajectoryGoal:
    base = dict(joint_names=('j3', 'j1', 'j2'), times=(1.0, 2.0),
                positions=((0.3, 0.1, 0.2), (0.6, 0.4, 0.5)), velocities=((), ()),
                accelerations=((), ()), efforts=((), ()))
    base.update(kw)
    return TrajectoryGoal(**base)


def rejected(g, now=NOW) -> GoalRejected:
    with pytest.raises(GoalRejected) as info:
        check_goal(g, NAMES, DEFAULTS, now)
    assert str(info.value) and '\n' not in str(info.value)
    return info.value


def test_a_valid_goal_is_reordered_into_the_controllers_joint_order():
    checked = check_goal(goal(), NAMES, DEFAULTS, NOW)
    assert checked.trajectory.joint_names == NAMES
    assert checked.trajectory.positions.tolist() == [[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]]
    assert checked.trajectory.velocities is None
    assert checked.start_ns is None                          # stamp 0: start now


def test_a_future_stamp_starts_the_trajectory_then():
    assert check_goal(goal(stamp_ns=NOW + 7), NAMES, DEFAULTS, NOW).start_ns == NOW + 7


@pytest.mark.parametrize('kw, code, words', [
    (dict(joint_names=()), GoalCode.INVALID_JOINTS, 'empty'),
    (dict(joint_names=('j3', 'j1', 'x')), GoalCode.INVALID_JOINTS, "'x'"),
    (dict(joint_names=('j3', 'j1', 'j1')), GoalCode.INVALID_JOINTS, 'twice'),
    (dict(joint_names=('j3', 'j1'), positions=((0.3, 0.1), (0.6, 0.4))),
     GoalCode.INVALID_JOINTS, 'missing: j2'),
    (dict(path_tolerance=(JointTolerance('elbow', 0.1),)), GoalCode.INVALID_JOINTS, 'elbow'),
    (dict(multi_dof_joints=1), GoalCode.INVALID_GOAL, 'multi_dof'),
    (dict(times=(), positions=(), velocities=(), accelerations=(), efforts=()),
     GoalCode.INVALID_GOAL, 'no points'),
    (dict(stamp_ns=1_000_000_000), GoalCode.OLD_HEADER_TIMESTAMP, 'before the controller'),
    (dict(positions=((0.3, 0.1), (0.6, 0.4, 0.5))), GoalCode.INVALID_GOAL, 'point 0: 2 pos'),
    (dict(velocities=((0.0, 0.0, 0.0), ())), GoalCode.INVALID_GOAL, 'point 1: 0 velocities'),
    (dict(efforts=((1.0, 1.0, 1.0), ())), GoalCode.INVALID_GOAL, 'efforts'),
    (dict(accelerations=((0.0,) * 3, (0.0,) * 3)), GoalCode.INVALID_GOAL, 'without vel'),
    (dict(times=(2.0, 2.0)), GoalCode.INVALID_GOAL, 'increase strictly'),
    (dict(times=(-1.0, 2.0)), GoalCode.INVALID_GOAL, 'point 0 is -1'),
    (dict(times=(1.0, math.nan)), GoalCode.INVALID_GOAL, 'point 1 is nan'),
    (dict(positions=((0.3, math.nan, 0.2), (0.6, 0.4, 0.5))), GoalCode.INVALID_GOAL,
     'positions of joint j1 is nan'),
    (dict(goal_tolerance=(JointTolerance('j2', -0.5),)), GoalCode.INVALID_GOAL,
     'j2: position = -0.5'),
    (dict(path_tolerance=(JointTolerance('j2', 0.0, math.inf),)), GoalCode.INVALID_GOAL,
     'velocity = inf'),
    (dict(goal_time_tolerance=-1.0), GoalCode.INVALID_GOAL, 'goal_time_tolerance'),
])
def test_each_rule_rejects_with_its_code_and_reason(kw, code, words):
    err = rejected(goal(**kw))
    assert err.code == code
    assert words in str(err)


def test_a_stamp_whose_trajectory_still_runs_is_not_old():
    # stamped 4 s, ends at 6 s > now (5 s): accepted, started now (a past stamp never jumps)
    assert check_goal(goal(stamp_ns=4_000_000_000), NAMES, DEFAULTS, NOW).start_ns is None


def test_tolerance_values_follow_joint_tolerance_msg():
    assert resolve_tolerance(0.1, 0.0, 'x') == 0.1            # 0: the default
    assert resolve_tolerance(0.1, -1.0, 'x') == math.inf      # -1: none
    assert resolve_tolerance(0.1, 0.3, 'x') == 0.3
    with pytest.raises(GoalRejected):
        resolve_tolerance(0.1, -0.2, 'x')


def test_goal_tolerances_override_the_defaults_per_joint():
    s = TrajectoryGoalSettings(path_position_tolerance=0.2, goal_position_tolerance=0.01,
                               goal_time_tolerance=0.0)
    g = goal(path_tolerance=(JointTolerance('j2', 0.05, -1.0),),
             goal_tolerance=(JointTolerance('j3', -1.0, 0.3, 9.0),), goal_time_tolerance=0.5)
    tol = check_goal(g, NAMES, s, NOW).tolerances
    assert tol.path_position.tolist() == [0.2, 0.05, 0.2]
    assert tol.path_velocity.tolist() == [math.inf] * 3        # default 0: not checked
    assert tol.goal_position.tolist() == [0.01, 0.01, math.inf]
    assert tol.goal_velocity.tolist() == [0.05, 0.05, 0.3]
    assert tol.goal_time == 0.5
    assert check_goal(goal(), NAMES, s, NOW).tolerances.goal_time == math.inf  # 0: wait


def monitor(**tol):
    base = dict(path_position=np.full(3, 0.1), path_velocity=np.full(3, math.inf),
                goal_position=np.full(3, 0.01), goal_velocity=np.full(3, 0.05), goal_time=1.0)
    base.update(tol)
    return GoalMonitor(NAMES, Tolerances(**base), t_start=10.0, duration=2.0,
                       final_position=[1.0, 2.0, 3.0], feedback_period=0.05)


def test_path_tolerance_is_checked_while_the_trajectory_runs_only():
    m = monitor()
    qd = np.array([0.5, 0.5, 0.5])
    assert m.update(9.0, qd, np.zeros(3), qd + 1.0, np.zeros(3)) is None   # before start
    assert m.update(10.5, qd, np.zeros(3), qd + [0, 0.09, 0], np.zeros(3)) is None
    out = m.update(10.6, qd, np.zeros(3), qd + [0, 0.11, 0], np.zeros(3))
    assert (out.status, out.code) == ('aborted', GoalCode.PATH_TOLERANCE_VIOLATED)
    assert 'joint j2 position error -0.11 rad exceeds 0.1 rad' in out.message


def test_the_goal_succeeds_inside_the_goal_tolerance_after_the_end():
    m = monitor()
    final = np.array([1.0, 2.0, 3.0])
    assert m.update(12.0, final, np.zeros(3), final + 0.02, np.zeros(3)) is None
    out = m.update(12.4, final, np.zeros(3), final + 0.005, np.full(3, 0.04))
    assert (out.status, out.code, out.message) == ('succeeded', GoalCode.SUCCESSFUL, '')


def test_the_goal_aborts_when_the_goal_time_tolerance_has_passed():
    m = monitor()
    final = np.array([1.0, 2.0, 3.0])
    assert m.update(12.99, final, np.zeros(3), final, np.array([0, 0, 0.2])) is None
    out = m.update(13.01, final, np.zeros(3), final, np.array([0, 0, 0.2]))
    assert (out.status, out.code) == ('aborted', GoalCode.GOAL_TOLERANCE_VIOLATED)
    assert 'joint j3 velocity error -0.2 rad/s exceeds 0.05 rad/s' in out.message


def test_an_unlimited_goal_time_waits_indefinitely():
    m = monitor(goal_time=math.inf)
    final = np.array([1.0, 2.0, 3.0])
    assert m.update(1e6, final, np.zeros(3), final + 1.0, np.zeros(3)) is None


def test_feedback_is_due_at_its_period_of_controller_time():
    m = monitor()
    due = [t for t in np.arange(10.0, 10.5, 0.002) if m.feedback_due(float(t))]
    assert len(due) == 10 and due[0] == 10.0
    assert np.allclose(np.diff(due), 0.05, atol=0.0021)


def test_without_a_path_tolerance_any_tracking_error_is_allowed_while_running():
    m = monitor(path_position=np.full(3, math.inf))
    qd = np.zeros(3)
    assert m.update(11.0, qd, qd, qd + 5.0, qd + 5.0) is None
