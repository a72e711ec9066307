"""Cost of one rclpy message in one process: build, publish, take, read, three ways.

A JointState of one joint (the cascade's typical message) is published and received by a
subscription of the same node under the EventsExecutor, --count times:
- objects: built with convert.make_joint_state, published as a message object (rclpy
  converts it to C and back), its position read with convert.read_joint_field;
- codec: what the cascade nodes do: encoded with convert.joint_state_bytes, published as
  bytes, taken with `raw=True`, decoded by flexarm_msgs_py.cdr and read the same way;
- raw: the same bytes every time, nothing decoded (the floor of rclpy + DDS alone).
Prints µs per message (median of --repeats) and the ratio objects / codec. Then the codec
alone, per call, for the cascade's messages (3-joint joint_states, 1-gauge strain, the
6-mode + 1-disturbance estimate, tip_accel Imu): encode and decode by the cached layout
(flexarm_msgs_py/cdr_layout.py, what a running stream takes) against the first-sample path
(a layout built for the call; the field-by-field reader).

    .venv/bin/python bench/rclpy_message_cost.py [--count 3000] [--repeats 5]
Last line: ``object_us=<a> codec_us=<c> raw_us=<b> ratio=<a/c>``
"""
from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from flexarm_nodes.runtime.domain import acquire_domain_id, release_domain_id
from flexarm_nodes.runtime.env import apply_ros_defaults

sys.path.insert(0, str(Path(__file__).resolve().parent))
from timing import time_call  # noqa: E402  (bench/ sibling module)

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


def codec_us(repeats: int, calls: int = 5000) -> list[tuple[str, float, float, float, float]]:
    """(message, encode cached, encode uncached, decode cached, decode field by field) µs."""
    from flexarm_msgs_py import cdr
    from flexarm_msgs_py.cdr_layout import ImuLayout

    def us(fn) -> float:
        return time_call(fn, calls, repeats)

    v3, v1, v7 = np.array([0.1, 0.2, 0.3]), np.array([3.0]), np.arange(7.0)
    cases = [('joint_states (3 joints)', ('joint1', 'joint2', 'joint3'), (v3, v3, v3)),
             ('strain (1 gauge)', ('gauge_root',), (v1, None, None)),
             ('estimate (6 modes + 1)', tuple(f'mode{i}' for i in range(6)) + ('tau_hub',),
              (v7, v7, v7))]
    rows = [_joint_state_row(us, *case) for case in cases]
    acc = np.array([0.0, 0.3, 0.0])
    imu = cdr.encode_imu(123, 'tip', acc, 0.01)
    cov = np.diag([0.01] * 3).tobytes()
    rows.append(('tip_accel (Imu)', us(lambda: cdr.encode_imu(123, 'tip', acc, 0.01)),
                 us(lambda: ImuLayout('tip', cdr.IMU_UNKNOWN).encode(123, acc, cov)),
                 us(lambda: cdr.decode_imu(imu)), us(lambda: cdr.read_imu(imu))))
    return rows


def _joint_state_row(us, label: str, names: tuple, arrays: tuple):
    from flexarm_msgs_py import cdr
    from flexarm_msgs_py.cdr_layout import JointStateLayout

    data = cdr.encode_joint_state(names, 123, *arrays)
    lens = tuple(0 if a is None else a.size for a in arrays)
    full = [np.empty(0) if a is None else a for a in arrays]
    return (label, us(lambda: cdr.encode_joint_state(names, 123, *arrays)),
            us(lambda: JointStateLayout('', names, lens).encode(123, full)),
            us(lambda: cdr.decode_joint_state(data)), us(lambda: cdr.read_joint_state(data)))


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
    print(f'codec alone, µs per call (median of {args.repeats} x 5000):')
    print(f'  {"message":26s} {"encode":>8s} {"1st":>6s} {"decode":>8s} {"1st":>6s}')
    for label, enc, enc1, dec, dec1 in codec_us(args.repeats):
        print(f'  {label:26s} {enc:8.2f} {enc1:6.2f} {dec:8.2f} {dec1:6.2f}')
    print(f'object_us={res["objects"]:.1f} codec_us={res["codec"]:.1f} raw_us={res["raw"]:.1f} '
          f'ratio={res["objects"] / res["codec"]:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
