"""FollowJointTrajectory converters: a goal read field for field, feedback error =
desired − actual, a result with its code and string."""
import numpy as np
import pytest

from flexarm_msgs_py.follow_joint_trajectory import (
    make_trajectory_feedback,
    make_trajectory_result,
    read_trajectory_goal,
)
from flexarm_msgs_py.values import JointTolerance

pytestmark = pytest.mark.ros

fjt = pytest.importorskip('control_msgs.action')


def test_a_goal_is_read_as_sent():
    from control_msgs.msg import JointTolerance as Tol
    from trajectory_msgs.msg import JointTrajectoryPoint

    g = fjt.FollowJointTrajectory.Goal()
    g.trajectory.joint_names = ['b', 'a']
    g.trajectory.header.stamp.sec, g.trajectory.header.stamp.nanosec = 3, 5
    for k, (pos, vel) in enumerate((([1.0, 2.0], [0.1, 0.2]), ([3.0, 4.0], []))):
        p = JointTrajectoryPoint(positions=pos, velocities=vel)
        p.time_from_start.sec, p.time_from_start.nanosec = k, 500_000_000
        g.trajectory.points.append(p)
    g.path_tolerance.append(Tol(name='a', position=0.1, velocity=-1.0))
    g.goal_time_tolerance.sec = 2
    goal = read_trajectory_goal(g)
    assert goal.joint_names == ('b', 'a')
    assert goal.times == (0.5, 1.5)
    assert goal.positions == ((1.0, 2.0), (3.0, 4.0))
    assert goal.velocities == ((0.1, 0.2), ())
    assert goal.accelerations == ((), ()) and goal.efforts == ((), ())
    assert goal.stamp_ns == 3_000_000_005
    assert goal.multi_dof_joints == 0
    assert goal.path_tolerance == (JointTolerance('a', 0.1, -1.0, 0.0),)
    assert goal.goal_tolerance == () and goal.goal_time_tolerance == 2.0


def test_feedback_error_is_desired_minus_actual():
    fb = make_trajectory_feedback(('a', 'b'), 7_000_000_000, 1.25,
                                  (np.array([1.0, 2.0]), np.array([0.5, 0.0]),
                                   np.array([0.0, 1.0])),
                                  (np.array([0.9, 2.2]), np.array([0.4, 0.1])))
    assert fb.header.stamp.sec == 7 and list(fb.joint_names) == ['a', 'b']
    assert list(fb.error.positions) == pytest.approx([0.1, -0.2])
    assert list(fb.error.velocities) == pytest.approx([0.1, -0.1])
    assert list(fb.desired.accelerations) == [0.0, 1.0]
    assert fb.actual.time_from_start.sec == 1 and fb.actual.time_from_start.nanosec == 25e7


def test_result_carries_code_and_string():
    r = make_trajectory_result(-4, 'path tolerance violated')
    assert (r.error_code, r.error_string) == (-4, 'path tolerance violated')
