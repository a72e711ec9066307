"""µs of process CPU per 500 Hz cycle of the per-sample work bench/node_cpu.py found, old
path against new, in one process (no DDS, no graph: robust to a loaded host as ratios).

- planner_js: what mpc_planner did with each 500 Hz joint_states sample: rclpy's message
  object (deserialize_message, as the executor builds it) + read_joint_field + the clock;
  now: the serialized sample kept (LatestSample.offer, with the clock), decoded only when a
  20 Hz tick reads it (cost per cycle = offer + 1/25 of a decode).
- planner_traj: the planned trajectory (K + 1 points) built and serialized every 20 Hz tick,
  per 500 Hz cycle; now skipped while nobody subscribes (0).
- plant_markers: arm_markers (30 Hz) built and serialized, per 500 Hz cycle; now skipped while
  nobody subscribes (0).
- shaper_pi: the velocity shaper + PI loop of velocity_controller (3 joints);
  controller_core: the whole VelocityController.step on tudora3 (with the gravity
  feed-forward's occasional Newton solve). With --controller-only these two only, so the
  same command runs on a tree from before the change (PYTHONPATH=<that tree>) for the ratio.

Median of --repeats. Last line: ``planner_js_us=<old>/<new> planner_traj_us=… plant_markers_us=…
shaper_pi_us=<us> controller_core_us=<us>`` (the last two: this tree's; 'old' and 'new' of
them are two runs on two trees).

    .venv/bin/python bench/hot_paths.py [--repeats 5] [--n 5000]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np

RATE = 500.0


def per_call_us(fn, n: int, repeats: int) -> float:
    out = []
    for _ in range(repeats):
        t0 = time.process_time()
        for _ in range(n):
            fn()
        out.append(1e6 * (time.process_time() - t0) / n)
    return statistics.median(out)


def controller_step():
    """A closure stepping tudora3's VelocityController at 500 Hz along a 0.3 rad/s ramp."""
    from flexarm_nodes.control.cascade import LimitSettings, PiSettings, build_limits, build_pi
    from flexarm_nodes.control.gravity import GravityFeedForward
    from flexarm_nodes.control.velocity_loop import VelocityController
    from flexarm_nodes.nodes.cascade_common import load_robot

    r = load_robot('tudora3')
    n = len(r.joint_names)
    vel = np.where(np.isfinite(r.velocity_limits), r.velocity_limits, 10.0)
    limits = build_limits(n, LimitSettings(tuple(r.position_limits[:, 0]),
                                           tuple(r.position_limits[:, 1]), tuple(vel), (80.0,)))
    ctl = VelocityController(r.joint_names, build_pi(r.inertia, r.torque_limits, PiSettings()),
                             limits, gravity=GravityFeedForward(r.gravity, n))
    q = np.array([-1.5708, -0.7854, 1.5708])
    v = np.zeros(3)
    ctl.set_reference(0.0, [0.3, 0.0, 0.0])
    k = [0]

    def ctl_step():
        k[0] += 1
        t = k[0] * 0.002
        ctl.set_reference(t, [0.3, 0.0, 0.0])
        ctl.step(t, 0.002, q + 0.3 * t * np.array([1.0, 0.0, 0.0]), v)

    return ctl_step


def shaper_pi_step():
    """A closure running the velocity shaper + PI loop of 3 joints once (no gravity)."""
    from flexarm_nodes.control.limits import JointLimits, VelocityShaper
    from flexarm_nodes.control.pi import PIVelocityLoop

    limits = JointLimits.build(3, [-3.0, -4.0, -2.6], [3.0, 0.8, 2.6], [2.0], [80.0])
    shaper = VelocityShaper(limits)
    pi = PIVelocityLoop([5.0, 4.0, 3.0], [50.0, 40.0, 30.0], [30.0, 30.0, 10.0])
    mu, xi = np.array([0.3, 0.0, 0.1]), np.zeros(3)
    q, v = np.array([-1.5, -0.7, 1.5]), np.zeros(3)

    def step():
        pi.update(shaper.shape(mu, xi, q, 0.002), v, 0.002)
    return step


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--repeats', type=int, default=5)
    ap.add_argument('--n', type=int, default=5000, help='calls per repeat (500 Hz paths)')
    ap.add_argument('--controller-only', action='store_true',
                    help='only controller_core (runs on a tree from before these changes too: '
                    'PYTHONPATH=<that tree>)')
    args = ap.parse_args()
    if args.repeats < 1 or args.n < 10:
        print('hot_paths: --repeats must be >= 1 and --n >= 10', file=sys.stderr)
        return 2
    if args.controller_only:
        sp = per_call_us(shaper_pi_step(), args.n, args.repeats)
        us = per_call_us(controller_step(), args.n, args.repeats)
        print(f'shaper_pi_us={sp:.1f} controller_core_us={us:.1f}')
        return 0
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState

    from flexarm_msgs_py.cdr import decode_joint_state
    from flexarm_msgs_py.convert import (
        joint_state_bytes,
        make_arm_markers,
        make_joint_trajectory,
        read_joint_field,
        stamp_to_ns,
    )
    from flexarm_msgs_py.values import Trajectory
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.nodes.streams import LatestSample

    names = ('joint1', 'joint2', 'joint3')
    data = joint_state_bytes(names, 123_456_789, [0.1, 0.2, 0.3], [0.0, 0.1, 0.2],
                             [1.0, 2.0, 3.0])

    class Clock:                     # rclpy's clock costs the same in both paths
        def now(self):
            return Clock

        nanoseconds = 0

    clock = Clock()

    def js_old():
        msg = deserialize_message(data, JointState)
        read_joint_field(msg, 'position', names, what='joint_states.position')
        stamp_to_ns(msg.header.stamp)
        clock.now()

    latest = LatestSample('joint_states', decode_joint_state, JointState, clock)

    def js_new_offer():
        latest.offer(data)

    def js_new_decode():
        latest.offer(data)
        view = latest.latest()
        read_joint_field(view, 'position', names, what='joint_states.position')
        stamp_to_ns(view.header.stamp)

    K = 50
    x = np.zeros((K + 1, 3))
    u = np.zeros((K, 3))

    def traj():
        velocities = np.vstack([u, np.zeros((1, 3))])
        t = Trajectory(names, np.arange(K + 1) * 0.05, x, velocities)
        serialize_message(make_joint_trajectory(t, 1))

    plant = build_plant('tudora3')
    plant.reset([-1.5708, -0.7854, 1.5708], None, static=True)

    def markers():
        serialize_message(make_arm_markers(1, 'world', plant.arm_polylines(1.0)))

    n, r = args.n, args.repeats
    old_js = per_call_us(js_old, n, r)
    new_js = per_call_us(js_new_offer, n, r) + per_call_us(js_new_decode, n // 25, r) / 25
    traj_us = per_call_us(traj, max(10, n // 25), r) * 20.0 / RATE
    markers_us = per_call_us(markers, max(10, n // 17), r) * 30.0 / RATE
    ctl_us = per_call_us(controller_step(), n, r)
    sp_us = per_call_us(shaper_pi_step(), n, r)
    print(f'{"path":<16}{"old µs/cycle":>14}{"new µs/cycle":>14}')
    for label, a, b in (('planner_js', old_js, new_js), ('planner_traj', traj_us, 0.0),
                        ('plant_markers', markers_us, 0.0), ('shaper_pi', sp_us, sp_us),
                        ('controller_core', ctl_us, ctl_us)):
        print(f'{label:<16}{a:>14.1f}{b:>14.1f}')
    print(f'planner_js_us={old_js:.1f}/{new_js:.1f} planner_traj_us={traj_us:.1f}/0 '
          f'plant_markers_us={markers_us:.1f}/0 shaper_pi_us={sp_us:.1f} '
          f'controller_core_us={ctl_us:.1f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
