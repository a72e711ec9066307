"""The interface packages built at set-up (scripts/build_interfaces.sh): tf2_msgs, control_msgs'
FollowJointTrajectory and flexarm_interfaces import, carry the ROS 2 Jazzy type hashes, and a
TFMessage travels between two rclpy nodes.

Expected RIHS01 values (a mismatch means DDS peers of a real Jazzy install would not match):
- tf2_msgs/msg/TFMessage, TF2Error: what rosbags' ROS2_JAZZY type store computes (an
  independent implementation over the Jazzy definitions; it is checked live below as well),
  equal to the `tf2_msgs__msg__TFMessage__TYPE_HASH` of Jazzy-generation rosidl_generator_c
  headers published in public repositories.
- control_msgs/action/FollowJointTrajectory and its _Goal: the
  `control_msgs__action__FollowJointTrajectory{,_Goal}__TYPE_HASH` of a Jazzy-generation
  rosidl_generator_c header published in a public repository (control_msgs 5.x).
"""
from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros

JAZZY_HASHES = {
    'tf2_msgs/msg/TFMessage':
        'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087',
    'tf2_msgs/msg/TF2Error':
        'RIHS01_db2485e7d6a0ec75bf087e058ee45df682acc3a621ca7780503d10aac141809a',
    'control_msgs/action/FollowJointTrajectory':
        'RIHS01_738ebcb7a2d7cfa42f9f1001cc99ce3a4383d1cfe508015d9be8485e4b1c66f6',
    'control_msgs/action/FollowJointTrajectory_Goal':
        'RIHS01_8a9060704b269608f5a340934cc26e66869dd14bdac29e2e7fd9ec8b9882d205',
}


def installed_hash(type_name: str) -> str:
    """The hash rosidl stored in the installed <Type>.json (first entry = the type itself)."""
    from ament_index_python.packages import get_package_share_directory

    pkg, kind, name = type_name.split('/')
    base = name.split('_')[0] if kind == 'action' else name
    doc = json.loads((Path(get_package_share_directory(pkg)) / kind / f'{base}.json')
                     .read_text())
    return next(h['hash_string'] for h in doc['type_hashes'] if h['type_name'] == type_name)


def test_interfaces_import():
    try:
        from control_msgs.action import FollowJointTrajectory
        from flexarm_interfaces.action import MoveToGoal
        from tf2_msgs.msg import TFMessage
    except ImportError as err:
        pytest.fail(f'{err}: run scripts/setup.sh (it builds interfaces/)')
    assert TFMessage().transforms == []
    fb = FollowJointTrajectory.Feedback()
    assert hasattr(fb, 'actual') and hasattr(fb, 'multi_dof_error')
    goal = MoveToGoal.Goal(joint_names=['joint1'], positions=[0.5])
    assert list(goal.positions) == [0.5]
    assert {'distance_to_goal', 'controllability', 'solve_time'} <= \
        set(MoveToGoal.Feedback.get_fields_and_field_types())
    assert MoveToGoal.Result.SUCCESS == 0


@pytest.mark.parametrize('type_name', sorted(JAZZY_HASHES))
def test_type_hashes_are_the_jazzy_ones(type_name):
    assert installed_hash(type_name) == JAZZY_HASHES[type_name]


@pytest.mark.parametrize('type_name', ['tf2_msgs/msg/TFMessage', 'tf2_msgs/msg/TF2Error'])
def test_tf2_hashes_equal_rosbags_jazzy_store(type_name):
    from rosbags.typesys import Stores, get_typestore

    assert get_typestore(Stores.ROS2_JAZZY).hash_rihs01(type_name) == JAZZY_HASHES[type_name]


def test_tf_message_between_two_nodes(ros_context):
    from geometry_msgs.msg import TransformStamped
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from tf2_msgs.msg import TFMessage

    from flexarm_nodes.nodes.bag_qos import type_hash_text

    talker = Node('tf_talker', context=ros_context)
    listener = Node('tf_listener', context=ros_context)
    got: list[TFMessage] = []
    pub = talker.create_publisher(TFMessage, 'tf_test', 10)
    listener.create_subscription(TFMessage, 'tf_test', got.append, 10)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(talker)
    ex.add_node(listener)
    tf = TransformStamped()
    tf.header.frame_id, tf.child_frame_id = 'world', 'link1'
    tf.transform.translation.x = 0.25
    tf.transform.rotation.w = 1.0
    deadline = time.monotonic() + 30
    while not got and time.monotonic() < deadline:
        pub.publish(TFMessage(transforms=[tf]))
        ex.spin_once(timeout_sec=0.1)
    try:
        assert got, 'no TFMessage received within 30 s'
        (t,) = got[0].transforms
        assert (t.child_frame_id, t.transform.translation.x) == ('link1', 0.25)
        (info,) = listener.get_publishers_info_by_topic('/tf_test')
        assert type_hash_text(info.topic_type_hash) == JAZZY_HASHES['tf2_msgs/msg/TFMessage']
    finally:
        ex.shutdown()
        talker.destroy_node()
        listener.destroy_node()
