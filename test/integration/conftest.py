"""Integration helpers: a probe node in the test process that talks to real node processes.

The probe subscribes to the plant's outputs, publishes commands, and lets a test spin until a
condition holds or a deadline passes (never sleeps). `on(key, fn)` runs fn(msg) on every
message of a topic, e.g. a lockstep controller answering joint_states(t_k) with
motor_effort(t_k).
"""
from __future__ import annotations

import time
from collections import defaultdict
from collections.abc import Callable

import pytest

from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic

LISTEN = ('joint_states', 'strain', 'tip_accel', 'status', 'clock', 'robot_description',
          'arm_markers')
SEND = ('motor_effort', 'pzt_voltage', 'disturbance')


def spin_until(executor, cond: Callable[[], bool], timeout: float) -> bool:
    """Spin `executor` (finite timeouts, never a sleep) until cond() or the deadline; returns
    cond(). Shared by every test-side observer."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if cond():
            return True
        executor.spin_once(timeout_sec=0.02)
    return cond()


class Probe:
    """A test-side node in namespace `ns` recording (wall time, msg) per topic key."""

    def __init__(self, ctx, ns: str = '/flexarm') -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        self.node = rclpy.create_node('probe', namespace=ns, context=ctx)
        self.msgs: dict[str, list] = defaultdict(list)
        self.hooks: dict[str, list[Callable]] = defaultdict(list)
        for key in LISTEN:
            spec = topic(key)
            self.node.create_subscription(spec.msg_class(), spec.name,
                                          self._recorder(key), topic_qos(key))
        self.pub = {}
        for key in SEND:
            spec = topic(key)
            self.pub[key] = self.node.create_publisher(spec.msg_class(), spec.name,
                                                       topic_qos(key))
        self.executor = EventsExecutor(context=ctx)
        self.executor.add_node(self.node)

    def _recorder(self, key: str):
        def cb(msg):
            self.msgs[key].append(msg)
            for fn in self.hooks[key]:
                fn(msg)
        return cb

    def on(self, key: str, fn: Callable) -> None:
        self.hooks[key].append(fn)

    def spin_until(self, cond: Callable[[], bool], timeout: float) -> bool:
        """Spin (finite timeouts) until cond() or the deadline; returns cond()."""
        return spin_until(self.executor, cond, timeout)

    def spin_for(self, duration: float) -> None:
        """Keep receiving for `duration` wall seconds (to check that nothing else arrives)."""
        self.spin_until(lambda: False, duration)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()


@pytest.fixture
def probe(ros_context, request):
    p = Probe(ros_context)
    try:
        yield p
    finally:
        # stop the node processes first: destroying a participant while its peers are still
        # talking is where Fast DDS teardown deadlocks have been seen
        if 'procs' in request.fixturenames:
            request.getfixturevalue('procs').stop()
        p.close()
