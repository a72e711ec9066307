"""The one main loop every flexarm node runs.

Applies the ROS environment defaults, initialises rclpy, builds the node (a ConfigError
becomes a one-line message and exit code 2), spins an EventsExecutor with finite timeouts so
SIGINT/SIGTERM are honoured (DESIGN §8), and tears down cleanly.
"""
from __future__ import annotations

import sys
from collections.abc import Callable

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.runtime.env import apply_ros_defaults

SPIN_TIMEOUT_S = 0.1


def run_node(factory: Callable[[], object], prog: str, argv: list[str] | None = None) -> int:
    """Create the node with `factory()` and spin it until shutdown. Returns an exit code."""
    apply_ros_defaults()
    import rclpy
    from rclpy.executors import ExternalShutdownException
    from rclpy.experimental import EventsExecutor

    rclpy.init(args=sys.argv if argv is None else argv)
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
        while rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_TIMEOUT_S)
            if getattr(node, 'exit_code', None) is not None:
                code = int(node.exit_code)
                break
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close is not None:
                close()
            node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return code
