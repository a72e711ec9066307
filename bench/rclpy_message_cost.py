"""Cost of one rclpy message in one process: build, publish, take, read, three ways.

A JointState of one joint (the cascade's typical message) is published and received by a
subscription of the same node under the EventsExecutor, --count times:
- objects: built with convert.make_joint_state, published as a message object (rclpy
  converts it to C and back), its position read with convert.read_joint_field;
- codec: what the cascade nodes do: encoded with convert.joint_state_bytes, published as
  bytes, taken with `raw=True`, decoded by flexarm_msgs_py.cdr and read the same way;
- raw: the same bytes every time, nothing decoded (the floor of rclpy + DDS alone).
Prints µs per message (median of --repeats) and the ratio objects / codec.

    .venv/bin/python bench/rclpy_message_cost.py [--count 3000] [--repeats 5]
Last line: ``object_us=<a> codec_us=<c> raw_us=<b> ratio=<a/c>``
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

MODES = ('objects', 'codec', 'raw')


def per_message_us(mode: str, count: int) -> float:
    import rclpy
    from rclpy.experimental import EventsExecutor

    from flexarm_msgs_py import convert as cv
    from flexarm_msgs_py.cdr import decode_joint_state
    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import topic

    spec = topic('joint_states')
    node = rclpy.create_node('message_cost')
    got = []
    one = np.ones(1)
    names = ('j1',)
    fixed = cv.joint_state_bytes(names, 1, one, one, one)
    build = {'objects': lambda k: cv.make_joint_state(names, k, one, one, one),
             'codec': lambda k: cv.joint_state_bytes(names, k, one, one, one),
             'raw': lambda k: fixed}[mode]
    read = {'objects': lambda m: cv.read_joint_field(m, 'position', names),
            'codec': lambda b: cv.read_joint_field(decode_joint_state(b), 'position', names),
            'raw': lambda b: None}[mode]
    node.create_subscription(spec.msg_class(), '/message_cost',
                             lambda m: got.append(read(m)), topic_qos('joint_states'),
                             raw=mode != 'objects')
    pub = node.create_publisher(spec.msg_class(), '/message_cost', topic_qos('joint_states'))
    ex = EventsExecutor()
    ex.add_node(node)
    t0 = time.perf_counter()
    for i in range(count):
        pub.publish(build(i))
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
        for mode in MODES:
            per_message_us(mode, 200)   # warm-up
            res[mode] = statistics.median(per_message_us(mode, args.count)
                                          for _ in range(args.repeats))
            print(f'{mode}: {res[mode]:.1f} µs per build + publish + receive + read (median '
                  f'of {args.repeats} x {args.count})')
    finally:
        rclpy.shutdown()
        release_domain_id(domain)
    print(f'object_us={res["objects"]:.1f} codec_us={res["codec"]:.1f} raw_us={res["raw"]:.1f} '
          f'ratio={res["objects"] / res["codec"]:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
