"""Round trips and rejections of the wire-contract converters."""
import numpy as np
import pytest

from flexarm_msgs_py import (
    LengthMismatchError,
    NonFiniteError,
    UnknownJointError,
    UnknownTopicError,
    topic,
)
from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.values import Level, StatusEntry, Trajectory, Wrench

J = ('j1', 'j2', 'j3')


def test_stamp_round_trip():
    for ns in (0, 1, 999_999_999, 1_000_000_000, 123_456_789_012):
        assert cv.stamp_to_ns(cv.ns_to_stamp(ns)) == ns


def test_joint_state_round_trip_and_reorder():
    msg = cv.make_joint_state(J, 5, position=[1, 2, 3], velocity=[4, 5, 6], effort=[7, 8, 9])
    assert cv.stamp_to_ns(msg.header.stamp) == 5
    np.testing.assert_array_equal(cv.read_joint_field(msg, 'velocity', J), [4, 5, 6])
    msg.name = ['j3', 'j1', 'j2']
    np.testing.assert_array_equal(cv.read_joint_field(msg, 'position', J), [2, 3, 1])


def test_joint_state_without_names_uses_joint_order():
    msg = cv.make_joint_state([], 0, position=[0.1, 0.2, 0.3])
    np.testing.assert_allclose(cv.read_joint_field(msg, 'position', J), [0.1, 0.2, 0.3])


def test_wrong_length_names_the_counts():
    msg = cv.make_joint_state([], 0, position=[0.1, 0.2])
    with pytest.raises(LengthMismatchError, match='expected 3 values, got 2'):
        cv.read_joint_field(msg, 'position', J)


def test_nan_is_rejected_with_index_and_value():
    msg = cv.make_joint_state(J, 0, effort=[0.0, float('nan'), 1.0])
    with pytest.raises(NonFiniteError, match=r'\[1\] = nan'):
        cv.read_joint_field(msg, 'effort', J)
    with pytest.raises(NonFiniteError, match='inf'):
        cv.check_vector([1.0, float('inf')], 2, 'goal')


def test_unknown_and_missing_joint_names():
    msg = cv.make_joint_state(['j1', 'j2', 'elbow'], 0, position=[0, 0, 0])
    with pytest.raises(UnknownJointError, match="'elbow'"):
        cv.read_joint_field(msg, 'position', J)
    msg = cv.make_joint_state(['j1', 'j2'], 0, position=[0, 0])
    with pytest.raises(LengthMismatchError, match='missing j3'):
        cv.read_joint_field(msg, 'position', J)
    msg = cv.make_joint_state(['j1', 'j1', 'j2'], 0, position=[0, 0, 0])
    with pytest.raises(UnknownJointError, match='twice'):
        cv.read_joint_field(msg, 'position', J)


def test_estimate_round_trip():
    msg = cv.make_estimate(3, ['m1', 'm2'], ['d1'], [0.1, 0.2], [1.0, 2.0], [0.5])
    p, v, d = cv.read_estimate(msg, ['m1', 'm2'], ['d1'])
    np.testing.assert_allclose(p, [0.1, 0.2])
    np.testing.assert_allclose(v, [1.0, 2.0])
    np.testing.assert_allclose(d, [0.5])


def test_imu_round_trip_marks_orientation_unknown():
    msg = cv.make_imu(0, 'tip', [1.0, -2.0, 9.8])
    assert msg.orientation_covariance[0] == -1.0
    np.testing.assert_allclose(cv.read_imu_accel(msg), [1.0, -2.0, 9.8])


def test_float64_array():
    msg = cv.make_float64_array([0.1, 0.2, 0.3])
    np.testing.assert_allclose(cv.read_float64_array(msg, 3), [0.1, 0.2, 0.3])
    with pytest.raises(LengthMismatchError):
        cv.read_float64_array(msg, 2)


def test_trajectory_round_trip_and_time_order():
    traj = Trajectory(J, np.array([0.0, 0.5, 1.0]), np.arange(9.0).reshape(3, 3),
                      np.ones((3, 3)), np.zeros((3, 3)))
    back = cv.read_joint_trajectory(cv.make_joint_trajectory(traj), J)
    np.testing.assert_allclose(back.times, traj.times)
    np.testing.assert_allclose(back.positions, traj.positions)
    np.testing.assert_allclose(back.velocities, traj.velocities)
    msg = cv.make_joint_trajectory(traj)
    msg.points[2].time_from_start.sec = 0
    with pytest.raises(LengthMismatchError, match='times must increase'):
        cv.read_joint_trajectory(msg, J)


def test_wrench_round_trip_and_unknown_link():
    w = Wrench('link1', np.array([1.0, 2.0, 3.0]), np.array([0.0, 0.0, 0.5]), 7)
    back = cv.read_wrench(cv.make_wrench(w), ['link1'])
    assert back.link == 'link1' and back.stamp_ns == 7
    np.testing.assert_allclose(back.force, w.force)
    with pytest.raises(UnknownJointError, match="'link1'"):
        cv.read_wrench(cv.make_wrench(w), ['base'])


def test_status_round_trip():
    entries = [StatusEntry('plant_sim', Level.WARN, 'stale torque', 'tudora3', {'age_s': '0.2'})]
    back = cv.read_status(cv.make_status(0, entries))
    assert back == entries


def test_topic_lookup():
    assert topic('joint_states').type == 'sensor_msgs/msg/JointState'
    assert topic('velocity_commands').name == 'velocity_controller/commands'
    with pytest.raises(UnknownTopicError, match='unknown topic key'):
        topic('jointstates')


@pytest.mark.parametrize('frame_id, link, frame', [
    ('link1', 'link1', 'link1'), ('world', 'link2', ''), ('', 'link2', '')])
def test_wrench_is_read_in_its_header_frame(frame_id, link, frame):
    from geometry_msgs.msg import WrenchStamped

    msg = WrenchStamped()
    msg.header.frame_id = frame_id
    msg.wrench.force.y = 2.0
    w = cv.read_wrench(msg, ('link1', 'link2'))
    assert (w.link, w.frame) == (link, frame)
    assert w.force.tolist() == [0.0, 2.0, 0.0]


def test_tf_message_round_trip_and_non_finite_rejected():
    from flexarm_msgs_py.values import FrameTransform

    frames = [FrameTransform('world', 'base_link', (0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0)),
              FrameTransform('base_link', 'turret', (0.1, -0.2, 0.3),
                             (0.0, 0.0, 0.479425538604203, 0.8775825618903728))]
    msg = cv.make_tf_message(1_500_000_000, frames)
    assert cv.read_tf_message(msg) == [(1_500_000_000, f) for f in frames]
    msg.transforms[1].transform.translation.y = float('nan')
    with pytest.raises(NonFiniteError, match=r'turret translation\[1\] = nan'):
        cv.read_tf_message(msg)
