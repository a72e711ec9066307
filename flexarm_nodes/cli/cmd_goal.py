"""`flexarm goal Q1 Q2 Q3`: a MoveToGoal action client of the mpc_planner (and `--cancel`).

Validates locally (3 finite values inside the planner's box limits, [EAMPC] Table 1; exit 2
before anything is sent), waits for the planner's ``<ns>/move_to_goal`` action server and
sends the goal. Without ``--wait`` it returns once the planner executes the goal (its first
feedback), or with the planner's answer if it refused the goal. With ``--wait`` it follows
the feedback until the result: a live progress line (distance to goal, solve time,
controllability, residual strain) redrawn in place on a terminal, plain lines once a second
otherwise. Ctrl-C (or the timeout) cancels the goal: the planner decelerates to rest.
``--cancel`` publishes the empty message on the ``goal`` topic (the planner's cancel of
whatever goal is active, from the action or the topic) and, with ``--wait``, waits until the
command is at rest (followed on ``status``). The ``goal`` topic stays for ``ros2 topic pub``
users; the newest goal from either path wins (the action goal it replaces ends STOPPED).

A goal outlives a planner restart while ``--wait`` follows it: a restarted planner reports
a new ``instance`` without a goal on ``status``, and the goal is sent again to the new
planner, which continues from the measured joint state; planner instances seen on status
before the action's response are taken for the accepting one (a planner killed before its
status named it is still told from a new one). A goal request that gets no answer (the new
server's reader not matched yet) is sent again after GOAL_RESEND_S, and an accepted goal the
planner says nothing of for SILENT_RESEND_S (no feedback, no status naming it: both lost
around a restart) is sent again — never while the planner's status names another goal,
which preempted this one. The goal topic
stays VOLATILE on purpose: a latched (TRANSIENT_LOCAL) goal would replay an old command to
every restarted planner, even one cancelled since, and a TRANSIENT_LOCAL subscription does
not match a VOLATILE publisher, so plain publishers such as ``ros2 topic pub`` would go
unheard.

Exit codes: 0 reached (with --wait), executing (without), at rest (--cancel --wait); 1 no
planner, timed out, preempted, cancelled or failed (the planner's reason on stderr); 2 bad
input, also a goal the planner refuses (INVALID_GOAL and its reason).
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
SILENT_RESEND_S = 3.0  # an accepted goal the planner said nothing of for this long is sent
                       # again (its feedback and status lost: a planner killed and
                       # restarted while its status never reached this client) [s]
LINE_PERIOD_S = (0.1, 1.0)   # progress line interval on a terminal / otherwise [s]


def register(sub) -> None:
    p = sub.add_parser('goal', help='move the arm to a goal configuration (MPC planner)',
                       description='Send a joint-space goal to mpc_planner\'s move_to_goal '
                       'action ([EAMPC]) and, with --wait, follow it with a live progress '
                       'line; Ctrl-C cancels it. --cancel stops whatever goal is active, '
                       'smoothly. Equivalent on a full ROS install: ros2 action send_goal '
                       '--feedback <ns>/move_to_goal flexarm_interfaces/action/MoveToGoal '
                       '"{positions: [Q1, Q2, Q3]}", or without feedback ros2 topic pub --once '
                       '<ns>/goal sensor_msgs/msg/JointState "{position: [Q1, Q2, Q3]}"')
    p.add_argument('q', nargs='*', type=float, metavar='Q', help='joint angles (rad, or deg '
                   'with --deg), one per joint')
    p.add_argument('--deg', action='store_true', help='angles in degrees')
    p.add_argument('--wait', action='store_true', help='follow the goal until reached (else '
                   'return once the planner executes it)')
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
    """The goal through the action, --cancel through the goal topic."""
    if goal is None:
        return send_cancel(args)
    from flexarm_nodes.cli.goal_client import run_action_client

    return run_action_client(args, goal, names, follow_action)


def send_cancel(args: argparse.Namespace) -> int:
    """Publish the empty goal and follow it on status (rclpy imported here only)."""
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
    progress = GoalProgress(goal_id, cancel=True)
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
        msg = make_joint_state([], 0, position=[])
        msg.header.frame_id = goal_id
        return follow(progress, lambda: pub.publish(msg),
                      lambda: executor.spin_once(timeout_sec=0.05), time.monotonic,
                      timeout=args.timeout, wait=args.wait,
                      label='cancel',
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


def follow_action(client, now: Callable[[], float], *, timeout: float, wait: bool,
                  tty: bool = False, interrupted: Callable[[], bool] = lambda: False,
                  residual: Callable[[], float] = lambda: math.nan) -> int:
    """Send the goal through `client` (cli/goal_client.py's RosGoalClient, or a test's
    stand-in: send(), cancel(), spin_once(), and the attributes response, feedback, result,
    restarts, goal_id) and follow it to the exit code of the module docstring (ROS-free)."""
    client.send()
    start = sent = now()
    deadline = start + timeout
    restarts, last_line, open_line = 0, -math.inf, False

    def emit(text: str, err: bool = False) -> None:
        nonlocal open_line
        if open_line:
            print(flush=True)
            open_line = False
        print(text, file=sys.stderr if err else sys.stdout, flush=True)

    while now() < deadline:
        if interrupted():
            client.cancel()
            emit('flexarm goal: interrupted: goal cancelled', err=True)
            return 1
        client.spin_once()
        t = now()
        if client.result is not None:
            code, message = client.result
            if client.feedback is not None:
                line = progress_line(t - start, client.feedback, residual())
                if open_line:       # the live line, final
                    print(f'\r{line}\x1b[K', flush=True)
                    open_line = False
                else:
                    emit(line)
            if code == 0:
                emit(f'goal reached ({message})')
                return 0
            emit(f'flexarm goal: {"rejected" if code == 1 else "ended"} by the planner: '
                 f'{message}', err=True)
            return 2 if code == 1 else 1
        if client.response is False:
            emit('flexarm goal: the planner refused the goal request', err=True)
            return 1
        if client.restarts != restarts:
            restarts = client.restarts
            emit('flexarm goal: the planner restarted without the goal: resending it')
            client.send()
            sent = t
        elif client.response and not client.superseded and \
                t - max(sent, client.last_heard) >= SILENT_RESEND_S:
            # (never over another goal the planner follows now: that one preempted this)
            emit(f'flexarm goal: no word from the planner on the goal for '
                 f'{SILENT_RESEND_S:g} s: resending it')
            client.send()
            sent = t
        elif client.response is None and t - sent >= GOAL_RESEND_S:
            client.send()          # the request went unanswered (a reader still matching)
            sent = t
        if client.feedback is None:
            continue
        if not wait:
            emit(f'goal {client.goal_id[:8]} accepted and executing (not waiting for it): '
                 f'{progress_line(t - start, client.feedback, residual())}')
            return 0
        if t - last_line >= LINE_PERIOD_S[0 if tty else 1]:
            last_line = t
            line = progress_line(t - start, client.feedback, residual())
            if tty:
                print(f'\r{line}\x1b[K', end='', flush=True)
                open_line = True
            else:
                print(line, flush=True)
    client.cancel()
    why = ('accepted, but no feedback: is the planner receiving joint_states?'
           if client.response and client.feedback is None else 'goal cancelled')
    emit(f'flexarm goal: timed out after {timeout:g} s ({why})', err=True)
    return 1


def progress_line(t: float, feedback, residual: float = math.nan) -> str:
    """One progress line from a feedback (distance [rad], solve_time [s], controllability)."""
    distance, solve_time, controllability = feedback
    strain = 'n/a' if not math.isfinite(residual) else f'{residual:.1f} µε'
    ctrl = ' '.join(f'{c:.3f}' for c in controllability) or 'n/a'
    return (f't={t:5.1f}s  distance {distance:.4f} rad  solve {solve_time * 1e3:5.1f} ms  '
            f'controllability {ctrl}  residual strain {strain}')
