"""The one main loop every flexarm node runs, alone or with others in one process.

Applies the ROS environment defaults, initialises rclpy, builds the node(s) (a ConfigError
becomes a one-line message and exit code 2), spins one EventsExecutor with finite timeouts so
SIGINT/SIGTERM are honoured (docs/architecture.md, Safety), and tears down cleanly. The nodes
are :class:`ManagedNode` s (nodes/base.py's FlexarmNode is one). Several nodes in one process
(`run_nodes`) is rclpy's form of a component container: one executor thread, no process
switches between them, parameters addressed per node (`-p estimator:n_modes:=6`).
"""
from __future__ import annotations

import gc
import signal
import sys
from collections.abc import Callable, Sequence
from typing import Protocol

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.runtime.env import apply_ros_defaults
from flexarm_nodes.runtime.ros_args import check_ros_args, init_rclpy

SPIN_TIMEOUT_S = 0.1


class ManagedNode(Protocol):
    """What the runner needs of a node besides rclpy's Node API."""

    @property
    def exit_code(self) -> int | None:
        """None while running; the process exit code once the node has finished."""

    @property
    def thread_priority(self) -> int:
        """SCHED_FIFO priority the node asks for (0 = normal scheduling)."""

    def close(self) -> None:
        """Release what the node holds (called before destroy_node, also on signals)."""

    def destroy_node(self) -> None: ...


def run_node(factory: Callable[[], ManagedNode], prog: str, argv: list[str] | None = None,
             stop_deadline_s: float = 3.0) -> int:
    """Create the node with `factory()` and spin it until shutdown. Returns an exit code."""
    return run_nodes([factory], prog, argv, stop_deadline_s)


def run_nodes(factories: Sequence[Callable[[], ManagedNode]], prog: str,
              argv: list[str] | None = None, stop_deadline_s: float = 3.0) -> int:
    """Create every node (in order) and spin them in one executor until shutdown or until one
    of them has an `exit_code`. Returns an exit code.

    SIGINT/SIGTERM only set a flag that the spin loop checks between finite spins: no
    KeyboardInterrupt is ever raised inside a callback (which, under the EventsExecutor, would
    abort the interpreter), and the node's `close()` always runs (bags are finalised). The
    stop guard (runtime/stop_guard.py) steps a SCHED_FIFO process down on the first signal
    and ends a process that has not finished `stop_deadline_s` after it; it also drops FIFO
    scheduling when the process overloads a core.
    """
    apply_ros_defaults()
    args = sys.argv if argv is None else argv
    if reason := check_ros_args(args) or init_rclpy(args):  # bad command line: one line
        print(f'{prog}: {reason}', file=sys.stderr)
        return 2
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    from flexarm_nodes.runtime.stop_guard import StopGuard

    stop: list[int] = []
    previous = {sig: signal.signal(sig, lambda signum, _frame: stop.append(signum))
                for sig in (signal.SIGINT, signal.SIGTERM)}
    nodes: list[ManagedNode] = []

    def step_down(reason: str) -> None:
        if nodes:
            nodes[0].get_logger().warning(reason)

    guard = StopGuard(stop.append, step_down, deadline_s=stop_deadline_s).start()
    code = 0
    try:
        try:
            for factory in factories:
                nodes.append(factory())
        except ConfigError as err:
            print(f'{prog}: {err}', file=sys.stderr)
            return 2
        # what start-up allocated (models, solvers, imports) is never garbage: keep it out of
        # the collector, so a full collection does not stall a 500 Hz callback for ms
        gc.collect()
        gc.freeze()
        _apply_thread_priority(nodes)
        guard.raise_priority()
        executor = EventsExecutor()
        for node in nodes:
            executor.add_node(node)
        while rclpy.ok() and not stop:
            executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
            codes = [n.exit_code for n in nodes if n.exit_code is not None]
            if codes:
                code = int(codes[0])
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        # a second signal during teardown must not interrupt close()
        for sig in previous:
            signal.signal(sig, signal.SIG_IGN)
        try:
            for node in reversed(nodes):
                node.close()
                node.destroy_node()
        finally:
            if rclpy.ok():
                rclpy.shutdown()
            guard.close()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    return code


def _apply_thread_priority(nodes: list[ManagedNode]) -> None:
    """SCHED_FIFO for the whole process at the highest `thread_priority` its nodes ask for;
    a refusal is a warning, never fatal."""
    from flexarm_nodes.runtime.realtime import set_fifo_priority

    asks = [(n.thread_priority, n) for n in nodes]
    priority, node = max(asks, key=lambda a: a[0], default=(0, None))
    if priority <= 0:
        return
    reason = set_fifo_priority(priority)
    if reason is None:
        node.get_logger().info(f'SCHED_FIFO priority {priority} for every thread')
    else:
        node.get_logger().warning(f'thread_priority {priority}: {reason}')
