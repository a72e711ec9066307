"""`flexarm goal Q1 Q2 Q3`: send a goal configuration to the mpc_planner (and follow it).

Validates locally (3 finite values inside the planner's box limits, [EAMPC] Table 1), waits
for the planner to listen on ``<ns>/goal``, publishes (again every 0.5 s until the planner
answers: a first sample can be lost while it matches this new writer; it acknowledges a
repeat of the same goal id without restarting), and waits for its accept/reject. With
``--wait`` it prints progress (distance, controllability f11, residual strain) until the goal
is reached, rejected or the timeout passes. ``--cancel`` publishes the empty goal (the
planner's cancel convention) and, with ``--wait``, waits until the command is at rest.

A goal outlives a planner restart while ``--wait`` follows it: a restarted planner reports
a new ``instance`` without a goal on ``status``, and the goal is resent (same id) until the
new planner accepts it; it then continues from the measured joint state. The goal topic stays
VOLATILE on purpose: a latched (TRANSIENT_LOCAL) goal would replay an old command to every
restarted planner, even one cancelled since, and a TRANSIENT_LOCAL subscription does not
match a VOLATILE publisher (an offered durability must be at least the requested one), so
plain publishers such as ``ros2 topic pub`` with volatile durability would go unheard.

Exit codes: 0 accepted (reached with --wait; at rest with --cancel --wait), 1 no planner /
timed out / preempted, 2 bad input (also when the planner rejects the goal).
"""
from __future__ import annotations

import argparse
import math
import os
import sys
import time
from collections.abc import Callable

from flexarm_nodes.errors import ConfigError

GOAL_RESEND_S = 0.5   # resend period until the planner has answered the goal [s]


def register(sub) -> None:
    p = sub.add_parser('goal', help='send a goal configuration to the MPC planner',
                       description='Send a joint-space goal to mpc_planner ([EAMPC]). '
                       'An empty goal (--cancel) stops the arm smoothly. Equivalent on a full '
                       'ROS install: ros2 topic pub --once <ns>/goal sensor_msgs/msg/JointState '
                       '"{position: [Q1, Q2, Q3]}"')
    p.add_argument('q', nargs='*', type=float, metavar='Q', help='joint angles (rad, or deg '
                   'with --deg), one per joint')
    p.add_argument('--deg', action='store_true', help='angles in degrees')
    p.add_argument('--wait', action='store_true', help='follow the goal until reached')
    p.add_argument('--timeout', type=float, default=60.0, metavar='S',
                   help='give up after S seconds (default 60)')
    p.add_argument('--cancel', action='store_true', help='cancel the active goal')
    p.add_argument('--namespace', default='/flexarm', metavar='NS', help='arm namespace')
    p.add_argument('--robot', default='tudora3', help='robot (joint names) [tudora3]')
    p.add_argument('--discovery-timeout', type=float, default=10.0, metavar='S',
                   help='wait this long for the planner to appear (default 10)')
    p.set_defaults(func=run)


def check_args(args: argparse.Namespace):
    """Validated goal [rad] (None for --cancel); raises ConfigError with one line."""
    from flexarm_nodes.planning.errors import GoalRejected
    from flexarm_nodes.planning.goal import validate_goal
    from flexarm_nodes.planning.settings import MpcSettings

    if not (args.timeout > 0 and math.isfinite(args.timeout)):
        raise ConfigError(f'--timeout {args.timeout}: must be a positive number of seconds')
    if args.cancel:
        if args.q:
            raise ConfigError('--cancel takes no joint angles')
        return None
    q = [math.radians(v) for v in args.q] if args.deg else list(args.q)
    try:
        return validate_goal(q, MpcSettings(), _joint_names(args.robot))
    except GoalRejected as err:
        raise ConfigError(str(err)) from None


def _joint_names(robot: str) -> tuple[str, ...]:
    if robot == 'tudora3':
        return ('joint1', 'joint2', 'joint3')
    from flexarm_nodes.planning.factory import robot_model

    return tuple(robot_model(robot)[0])


def run(args: argparse.Namespace) -> int:
    goal = check_args(args)
    names = _joint_names(args.robot)
    return send(args, goal, names)


def send(args: argparse.Namespace, goal, names) -> int:
    """Publish and follow (rclpy imported here only)."""
    import rclpy
    from rclpy.experimental import EventsExecutor

    from flexarm_msgs_py.convert import make_joint_state, read_status
    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import topic
    from flexarm_nodes.planning.progress import GoalProgress, ResidualStrain

    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['flexarm-goal'])
    node = rclpy.create_node('flexarm_goal', namespace=args.namespace, context=ctx)
    executor = EventsExecutor(context=ctx)
    goal_id = f'cli-{os.getpid()}-{time.time_ns()}'
    progress = GoalProgress(goal_id, cancel=goal is None)
    residual = ResidualStrain()
    try:
        g, st, sg = topic('goal'), topic('status'), topic('strain')
        pub = node.create_publisher(g.msg_class(), g.name, topic_qos('goal'))

        def on_status(msg):
            for entry in read_status(msg):
                if entry.name == 'mpc_planner':
                    progress.on_status(entry.values, entry.message)

        def on_strain(msg):
            try:
                values = list(msg.position)
                residual.update(time.monotonic(), values)
            except (ValueError, TypeError):
                pass

        node.create_subscription(st.msg_class(), st.name, on_status, topic_qos('status'))
        node.create_subscription(sg.msg_class(), sg.name, on_strain, topic_qos('strain'))
        executor.add_node(node)  # after creating every entity
        full = f'{args.namespace.rstrip("/")}/{g.name}'
        deadline = time.monotonic() + args.discovery_timeout
        while pub.get_subscription_count() == 0 or node.count_publishers(st.name) == 0:
            if time.monotonic() > deadline:
                print(f'flexarm goal: no mpc_planner listening on {full} '
                      f'(after {args.discovery_timeout:g} s)', file=sys.stderr)
                return 1
            executor.spin_once(timeout_sec=0.05)
        msg = make_joint_state(names if goal is not None else [], 0,
                               position=goal if goal is not None else [])
        msg.header.frame_id = goal_id
        return follow(progress, lambda: pub.publish(msg),
                      lambda: executor.spin_once(timeout_sec=0.05), time.monotonic,
                      timeout=args.timeout, wait=args.wait,
                      label='cancel' if goal is None else goal_id,
                      residual=lambda: residual.value)
    finally:
        executor.shutdown()
        node.destroy_node()
        if ctx.ok():
            rclpy.shutdown(context=ctx)


def follow(progress, publish: Callable[[], None], spin_once: Callable[[], None],
           now: Callable[[], float], *, timeout: float, wait: bool, label: str,
           residual: Callable[[], float] = lambda: math.nan) -> int:
    """Publish the goal and follow `progress` (a GoalProgress fed by `spin_once`) until it
    is answered (or, with `wait`, done) or `timeout` [s] of `now()` passes; the exit code of
    the module docstring. The goal is published again every GOAL_RESEND_S while it is
    pending: not yet acknowledged, or lost by a restarted planner (ROS-free: the node's
    publish and spin are passed in)."""
    publish()
    start = sent = now()
    deadline = start + timeout
    last_print = -math.inf
    restarts = 0
    while now() < deadline:
        spin_once()
        if progress.restarts != restarts:
            restarts = progress.restarts
            print('flexarm goal: the planner restarted without the goal: resending it',
                  flush=True)
            sent = -math.inf
        if progress.outcome == 'pending' and now() - sent >= GOAL_RESEND_S:
            # the first sample can be lost while the planner's reader is still matching
            # this new writer; the planner acknowledges a repeat without restarting
            publish()
            sent = now()
        if progress.outcome == 'rejected':
            print(f'flexarm goal: rejected by the planner: {progress.reason}',
                  file=sys.stderr)
            return 2
        if not wait and progress.outcome != 'pending':
            print(f'goal {label} accepted')
            return 0
        if progress.done:
            print(progress.line(now() - start, residual()))
            if progress.outcome == 'preempted':
                print(f'flexarm goal: {progress.reason}', file=sys.stderr)
                return 1
            print('at rest' if progress.outcome == 'stopped' else 'goal reached')
            return 0
        t = now()
        if wait and progress.latest and t - last_print >= 0.5:
            last_print = t
            print(progress.line(t - start, residual()), flush=True)
    print(f'flexarm goal: timed out after {timeout:g} s ({progress.outcome})',
          file=sys.stderr)
    return 1
