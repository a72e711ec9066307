"""Helpers for live bag tests: a status watcher spinning with finite timeouts."""
from __future__ import annotations

import sys
import time
from pathlib import Path

import pytest

TALKER = str(Path(__file__).with_name('talker.py'))


@pytest.fixture
def status_watch(ros_context, request):
    """watch(predicate, timeout) → spins until predicate(latest recorder values) holds."""
    from rclpy.experimental import EventsExecutor
    from rclpy.node import Node

    from flexarm_msgs_py.convert import read_status
    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import topic

    node = Node('status_watch', namespace='/flexarm', context=ros_context)
    latest: dict[str, dict[str, str]] = {}

    def on_status(msg):
        for entry in read_status(msg):
            latest[entry.name] = dict(entry.values)

    node.create_subscription(topic('status').msg_class(), topic('status').name, on_status,
                             topic_qos('status'))
    executor = EventsExecutor(context=ros_context)
    executor.add_node(node)

    def watch(predicate, timeout: float = 30.0, procs=None) -> dict:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
            values = latest.get('recorder', {})
            if values and predicate(values):
                return values
            if procs is not None and len(procs.alive()) < len(procs.children):
                dead = [c.name for c in procs.children if c.proc.poll() is not None]
                raise AssertionError(f'processes exited early: {dead}')
        raise AssertionError(f'condition not reached in {timeout} s; last status {latest}')

    watch.node = node
    watch.executor = executor
    yield watch
    if 'procs' in request.fixturenames:      # peers first (see the integration conftest)
        request.getfixturevalue('procs').stop()
    executor.shutdown()
    node.destroy_node()


def talker_argv(count: int, rate: float = 500.0) -> list[str]:
    return [sys.executable, TALKER, str(count), str(rate)]
