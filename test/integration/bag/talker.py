"""Test publisher process: JointState + Imu streams, a latched String (real DDS).

Usage: python talker.py COUNT [RATE_HZ]. Waits until each stream has a subscriber, then
publishes COUNT JointStates and COUNT Imus (header stamps k/RATE, position[0] = k) on a wall
timer, then idles until SIGINT/SIGTERM.
"""
from __future__ import annotations

import sys

from flexarm_nodes.runtime.env import apply_ros_defaults


def main() -> int:
    apply_ros_defaults()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node

    from flexarm_msgs_py.convert import make_imu, make_joint_state, make_string
    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import topic

    count = int(sys.argv[1])
    rate = float(sys.argv[2]) if len(sys.argv) > 2 else 500.0
    rclpy.init()
    node = Node('talker', namespace='/flexarm')
    pubs = {key: node.create_publisher(topic(key).msg_class(), topic(key).name, topic_qos(key))
            for key in ('joint_states', 'tip_accel', 'robot_description')}
    pubs['robot_description'].publish(make_string('<robot name="test"/>'))
    state = {'k': 0}

    def tick():
        if state['k'] >= count or pubs['joint_states'].get_subscription_count() == 0 or \
                pubs['tip_accel'].get_subscription_count() == 0:
            return
        k = state['k']
        ns = int(round(k * 1e9 / rate))
        pubs['joint_states'].publish(make_joint_state(['j1', 'j2'], ns, position=[k, -k],
                                                      velocity=[0.0, 0.0]))
        pubs['tip_accel'].publish(make_imu(ns, 'tip', [0.0, 0.0, 9.81 + k * 1e-3]))
        state['k'] = k + 1

    node.create_timer(1.0 / rate, tick)
    executor = EventsExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
