"""Cost of one rclpy message in one process: publish + take + callback, objects vs raw CDR.

A JointState of one joint (the cascade's typical message) is published and received by a
subscription of the same node under the EventsExecutor, --count times, once as a message
object (rclpy converts to and from C on both ends) and once as serialised bytes
(`raw=True`). Prints µs per message (median of --repeats) and their ratio: what a raw-bytes
codec on the hot path could save per message.

    .venv/bin/python bench/rclpy_message_cost.py [--count 3000] [--repeats 5]
Last line: ``object_us=<a> raw_us=<b> ratio=<a/b>``
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np

from flexarm_nodes.runtime.domain import acquire_domain_id, release_domain_id
from flexarm_nodes.runtime.env import apply_ros_defaults


def per_message_us(raw: bool, count: int) -> float:
    import rclpy
    from rclpy.experimental import EventsExecutor
    from rclpy.serialization import serialize_message

    from flexarm_msgs_py import convert as cv
    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import topic

    spec = topic('joint_states')
    node = rclpy.create_node('message_cost')
    got = []
    msg = cv.make_joint_state(['j1'], 1, position=np.ones(1), velocity=np.ones(1),
                              effort=np.ones(1))
    data = serialize_message(msg) if raw else msg
    node.create_subscription(spec.msg_class(), '/message_cost', lambda m: got.append(1),
                             topic_qos('joint_states'), raw=raw)
    pub = node.create_publisher(spec.msg_class(), '/message_cost', topic_qos('joint_states'))
    ex = EventsExecutor()
    ex.add_node(node)
    t0 = time.perf_counter()
    for i in range(count):
        pub.publish(data)
        while len(got) <= i:
            ex.spin_once(timeout_sec=0.1)
    us = (time.perf_counter() - t0) / count * 1e6
    ex.shutdown()
    node.destroy_node()
    return us


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--count', type=int, default=3000)
    ap.add_argument('--repeats', type=int, default=5)
    args = ap.parse_args()
    apply_ros_defaults()
    domain = acquire_domain_id()
    os.environ['ROS_DOMAIN_ID'] = str(domain)
    import rclpy

    rclpy.init()
    try:
        res = {}
        for raw in (False, True):
            per_message_us(raw, 200)   # warm-up
            res[raw] = statistics.median(per_message_us(raw, args.count)
                                         for _ in range(args.repeats))
            print(f'{"raw CDR bytes" if raw else "message objects"}: {res[raw]:.1f} µs per '
                  f'publish + receive (median of {args.repeats} x {args.count})')
    finally:
        rclpy.shutdown()
        release_domain_id(domain)
    print(f'object_us={res[False]:.1f} raw_us={res[True]:.1f} ratio={res[False] / res[True]:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
