"""The rclpy side of `flexarm goal`: a MoveToGoal action client (cli/cmd_goal.py follows it).

:class:`RosGoalClient` sends the goal, keeps the latest feedback and the result of the goal
it sent last (an older request answered late is ignored: the newer goal preempts it on the
planner), and watches the planner's ``status`` for a restart that lost the goal
(:class:`flexarm_nodes.planning.progress.GoalProgress`). Ctrl-C sets a flag (no
KeyboardInterrupt inside an executor callback) that the follower turns into a cancel.
"""
from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable

from flexarm_nodes.planning.progress import GoalProgress, ResidualStrain

SPIN_S = 0.05
CANCEL_WAIT = 5.0   # how long Ctrl-C / a timeout waits for the planner's cancel answer [s]


class RosGoalClient:
    """One goal through the ``move_to_goal`` action (attributes as cmd_goal.follow_action
    reads them: response None/True/False, feedback (distance, solve_time, controllability),
    result (error_code, message), restarts, goal_id, last_heard: the monotonic time of the
    last response, feedback or status naming the goal)."""

    def __init__(self, node, executor, names, goal, cancel_wait: float) -> None:
        from rclpy.action import ActionClient

        from flexarm_msgs_py.topics import action

        spec = action('move_to_goal')
        self._cls = spec.action_class()
        self._client = ActionClient(node, self._cls, spec.name)
        self._executor = executor
        self._goal = self._cls.Goal(joint_names=list(names), positions=[float(v) for v in goal])
        self._cancel_wait = cancel_wait
        self._token: object = None
        self._handle = None
        self._progress: GoalProgress | None = None
        self.response: bool | None = None
        self.feedback: tuple | None = None
        self.result: tuple[int, str] | None = None
        self.restarts = 0
        self.goal_id = ''
        self._early: list = []   # planner status entries seen between send and the response
        self.last_heard = -float('inf')   # monotonic time of the last word on this goal
        self.superseded = False   # a planner status named another goal since the response
        self._instances: set[str] = set()   # planner instances seen on status

    def server_ready(self) -> bool:
        return self._client.server_is_ready()

    def spin_once(self) -> None:
        self._executor.spin_once(timeout_sec=SPIN_S)

    def send(self) -> None:
        """Send the goal (again: a new goal id; the previous request is forgotten)."""
        token = self._token = object()
        self.response, self._handle, self._progress = None, None, None
        self._early = []
        future = self._client.send_goal_async(
            self._goal, feedback_callback=lambda msg: self._on_feedback(token, msg))
        future.add_done_callback(lambda f: self._on_response(token, f))

    def cancel(self) -> None:
        """Cancel the goal sent last and wait (at most cancel_wait) for the planner's answer."""
        handle = self._handle
        if handle is None or self.result is not None:
            return
        future = handle.cancel_goal_async()
        deadline = time.monotonic() + self._cancel_wait
        while not future.done() and time.monotonic() < deadline:
            self.spin_once()

    def on_status(self, entries) -> None:
        """Planner status entries: a restart without this goal counts in `restarts`."""
        self._instances.update(e.values.get('instance', '') for e in entries
                               if e.name == 'mpc_planner')
        self._instances.discard('')
        progress = self._progress
        if progress is None:
            # the planner's 'accepted' event can arrive before the action's response: kept,
            # and replayed once the response names the goal id
            self._early.extend(e for e in entries if e.name == 'mpc_planner')
            return
        for entry in entries:
            if entry.name == 'mpc_planner':
                gid = entry.values.get('goal_id', '')
                if gid == self.goal_id:
                    self.last_heard = time.monotonic()
                elif gid:
                    self.superseded = True
                before = progress.restarts
                progress.on_status(entry.values, entry.message)
                if progress.restarts > before:
                    self.restarts += 1
                    self._progress = None

    def _on_response(self, token, future) -> None:
        if token is not self._token:
            return
        handle = future.result()
        self.response = bool(handle.accepted)
        self.last_heard = time.monotonic()
        if not handle.accepted:
            return
        self._handle = handle
        self.goal_id = bytes(handle.goal_id.uuid).hex()
        self._progress = GoalProgress(self.goal_id)
        self._progress.server_accepted(frozenset(self._instances))
        self.superseded = False
        early, self._early = self._early, []
        self.on_status([e for e in early if e.values.get('goal_id') == self.goal_id])
        handle.get_result_async().add_done_callback(lambda f: self._on_result(token, f))

    def _on_feedback(self, token, msg) -> None:
        if token is self._token:
            self.last_heard = time.monotonic()
            fb = msg.feedback
            self.feedback = (fb.distance_to_goal, fb.solve_time, tuple(fb.controllability))

    def _on_result(self, token, future) -> None:
        if token is self._token:
            res = future.result().result
            self.result = (int(res.error_code), res.message)


def run_action_client(args, goal, names, follow: Callable) -> int:
    """Set up rclpy, wait for the action server, follow the goal, tear down."""
    import rclpy
    from rclpy.experimental import EventsExecutor

    from flexarm_msgs_py.convert import read_status
    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import action, topic

    ctx = rclpy.Context()
    rclpy.init(context=ctx, args=['flexarm-goal'], signal_handler_options=_no_signals())
    node = rclpy.create_node('flexarm_goal', namespace=args.namespace, context=ctx)
    executor = EventsExecutor(context=ctx)
    residual = ResidualStrain()
    stop: list[int] = []
    previous = signal.signal(signal.SIGINT, lambda signum, _frame: stop.append(signum))
    try:
        client = RosGoalClient(node, executor, names, goal, CANCEL_WAIT)
        st, sg = topic('status'), topic('strain')

        def on_strain(msg):
            residual.update(time.monotonic(), list(msg.position))

        node.create_subscription(st.msg_class(), st.name,
                                 lambda msg: client.on_status(read_status(msg)),
                                 topic_qos('status'))
        node.create_subscription(sg.msg_class(), sg.name, on_strain, topic_qos('strain'))
        executor.add_node(node)  # after creating every entity
        deadline = time.monotonic() + args.discovery_timeout
        while not client.server_ready():
            if time.monotonic() > deadline or stop:
                full = f'{args.namespace.rstrip("/")}/{action("move_to_goal").name}'
                print(f'flexarm goal: no mpc_planner action server on {full} '
                      f'(after {args.discovery_timeout:g} s)', file=sys.stderr)
                return 1
            client.spin_once()
        return follow(client, time.monotonic, timeout=args.timeout, wait=args.wait,
                      tty=sys.stdout.isatty(), interrupted=lambda: bool(stop),
                      residual=lambda: residual.value)
    finally:
        signal.signal(signal.SIGINT, previous)
        executor.shutdown()
        node.destroy_node()
        if ctx.ok():
            rclpy.shutdown(context=ctx)


def _no_signals():
    """rclpy's own SIGINT handler off: Ctrl-C only sets the client's flag."""
    from rclpy.signals import SignalHandlerOptions

    return SignalHandlerOptions.NO
