"""A short-lived rclpy node for the command-line tools (`flexarm param`, `flexarm topic`).

Every wait has a deadline; a missing node or topic is a ConfigError (exit 2, one line).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from contextlib import contextmanager

from flexarm_nodes.errors import ConfigError


def node_name(name: str) -> str:
    """Fully qualified node name: '/flexarm/plant_sim' (a relative name gets a leading '/')."""
    name = name.strip()
    if not name or name == '/' or name.endswith('/') or ' ' in name:
        raise ConfigError(f'node name {name!r}: expected e.g. /flexarm/plant_sim')
    return name if name.startswith('/') else '/' + name


def topic_name(name: str) -> str:
    """Absolute topic name (a relative name gets a leading '/')."""
    name = name.strip()
    if not name or name == '/' or ' ' in name:
        raise ConfigError(f'topic name {name!r}: expected e.g. /flexarm/joint_states')
    return name if name.startswith('/') else '/' + name


@contextmanager
def cli_node(prog: str):
    """(node, spin_until) for a CLI: spin_until(predicate, timeout) spins until it holds and
    returns whether it did. Shuts its own context down on exit."""
    import rclpy
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = Node(f'flexarm_{prog}_{int(time.time() * 1000) % 100000}', context=ctx,
                start_parameter_services=False)
    ex = SingleThreadedExecutor(context=ctx)
    ex.add_node(node)

    def spin_until(predicate: Callable[[], bool], timeout: float) -> bool:
        deadline = time.monotonic() + timeout
        while not predicate():
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            ex.spin_once(timeout_sec=min(0.05, left))
        return True

    try:
        yield node, spin_until
    finally:
        ex.shutdown()
        node.destroy_node()
        if ctx.ok():
            rclpy.shutdown(context=ctx)


def call(node, spin_until, srv_type, service: str, request, timeout: float):
    """Call `service` and return the response; ConfigError when it does not answer."""
    client = node.create_client(srv_type, service)
    if not spin_until(client.service_is_ready, timeout):
        raise ConfigError(f'{service}: no such service within {timeout:g} s (is the node '
                          'running, in this ROS_DOMAIN_ID?)')
    future = client.call_async(request)
    if not spin_until(future.done, timeout) or future.result() is None:
        raise ConfigError(f'{service}: no answer within {timeout:g} s')
    return future.result()
