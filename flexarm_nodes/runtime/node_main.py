"""The one main loop every flexarm node runs.

Applies the ROS environment defaults, initialises rclpy, builds the node (a ConfigError
becomes a one-line message and exit code 2), spins an EventsExecutor with finite timeouts so
SIGINT/SIGTERM are honoured (DESIGN §8), and tears down cleanly.
"""
from __future__ import annotations

import signal
import sys
from collections.abc import Callable

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.runtime.env import apply_ros_defaults

SPIN_TIMEOUT_S = 0.1


def run_node(factory: Callable[[], object], prog: str, argv: list[str] | None = None) -> int:
    """Create the node with `factory()` and spin it until shutdown. Returns an exit code.

    SIGINT/SIGTERM only set a flag that the spin loop checks between finite spins: no
    KeyboardInterrupt is ever raised inside a callback (which, under the EventsExecutor, would
    abort the interpreter), and the node's `close()` always runs (bags are finalised).
    """
    apply_ros_defaults()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor
    from rclpy.signals import SignalHandlerOptions

    stop: list[int] = []
    previous = {sig: signal.signal(sig, lambda signum, _frame: stop.append(signum))
                for sig in (signal.SIGINT, signal.SIGTERM)}
    rclpy.init(args=sys.argv if argv is None else argv,
               signal_handler_options=SignalHandlerOptions.NO)
    node = None
    code = 0
    try:
        try:
            node = factory()
        except ConfigError as err:
            print(f'{prog}: {err}', file=sys.stderr)
            return 2
        executor = EventsExecutor()
        executor.add_node(node)
        while rclpy.ok() and not stop:
            executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
            if getattr(node, 'exit_code', None) is not None:
                code = int(node.exit_code)
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        # a second signal during teardown must not interrupt close()
        for sig in previous:
            signal.signal(sig, signal.SIG_IGN)
        try:
            if node is not None:
                close = getattr(node, 'close', None)
                if close is not None:
                    close()
                node.destroy_node()
        finally:
            if rclpy.ok():
                rclpy.shutdown()
            for sig, handler in previous.items():
                signal.signal(sig, handler)
    return code
