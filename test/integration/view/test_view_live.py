"""`flexarm view` on loopback between real processes: a Foxglove WebSocket client in the test
sees the graph's topics advertised with their ros2msg schemas, subscribes, and decodes the
CDR it receives (every message with --reliable); by default the relay subscribes in ROS best
effort, only while a client watches; it stops on SIGINT."""
from __future__ import annotations

import json
import os
import signal
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.ros
N = 300
TALKER = str(Path(__file__).parents[1] / 'bag' / 'talker.py')
TOPICS = ('/flexarm/joint_states', '/flexarm/tip_accel', '/flexarm/robot_description')


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _connect(port: int, child, timeout: float = 60.0):
    """Connect once the server listens (it starts after rclpy and discovery set-up)."""
    from websockets.sync.client import connect

    deadline = time.monotonic() + timeout
    while True:
        try:
            return connect(f'ws://127.0.0.1:{port}', subprotocols=['foxglove.sdk.v1'],
                           open_timeout=10)
        except ConnectionRefusedError:
            if time.monotonic() > deadline:
                raise
            try:   # wait on the process: an early exit fails the test at once
                code = child.proc.wait(timeout=0.1)
            except subprocess.TimeoutExpired:
                continue
            raise AssertionError(f'flexarm view exited with {code} before listening') from None


def _advertised(ws, wanted, timeout: float = 60.0) -> dict:
    channels: dict[str, dict] = {}
    deadline = time.monotonic() + timeout
    while not set(wanted) <= set(channels):
        frame = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
        if isinstance(frame, str):
            msg = json.loads(frame)
            if msg['op'] == 'advertise':
                channels.update({c['topic']: c for c in msg['channels']})
            elif msg['op'] == 'unadvertise':
                channels = {t: c for t, c in channels.items()
                            if c['id'] not in msg['channelIds']}
    return channels


def _view_argv(port: int, *extra: str) -> list[str]:
    return [sys.executable, '-m', 'flexarm_nodes.cli.main', 'view', '--port', str(port),
            '-x', 'rosout|parameter_events', *extra]


def _subscribe(ws, channels, topics) -> None:
    ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
        {'id': i + 1, 'channelId': channels[t]['id']} for i, t in enumerate(topics)]}))


def test_flexarm_view_relays_every_message_as_decodable_cdr_with_reliable(procs):
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import Imu, JointState
    from std_msgs.msg import String

    from flexarm_nodes.bag.msgdefs import message_definition

    port = _free_port()
    view = procs.start('view', _view_argv(port, '--reliable'))
    started_ns = time.time_ns()
    procs.start('talker', [sys.executable, TALKER, str(N), '200'])
    with _connect(port, view) as ws:
        info = json.loads(ws.recv(timeout=10))
        assert info['op'] == 'serverInfo'
        channels = _advertised(ws, TOPICS)
        assert not any(t.endswith(('/rosout', '/parameter_events')) for t in channels)
        js = channels['/flexarm/joint_states']
        assert (js['schemaName'], js['schemaEncoding'], js['encoding']) == \
            ('sensor_msgs/msg/JointState', 'ros2msg', 'cdr')
        assert js['schema'] == message_definition('sensor_msgs/msg/JointState')
        # the talker publishes only once the relay subscribed in ROS, which it does only
        # once a client subscribed here: every message of the run goes through the relay
        _subscribe(ws, channels, TOPICS)
        got: dict[int, list] = {1: [], 2: [], 3: []}
        deadline = time.monotonic() + 60
        while (len(got[1]) < N or len(got[2]) < N or not got[3]) and \
                time.monotonic() < deadline:
            frame = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
            if isinstance(frame, bytes) and frame[0] == 0x01:
                sub, log_ns = struct.unpack_from('<IQ', frame, 1)
                got[sub].append((log_ns, frame[13:]))
    states = [deserialize_message(p, JointState) for _t, p in got[1]]
    assert len(states) == N and all(list(m.name) == ['j1', 'j2'] for m in states)
    assert [m.position[0] for m in states] == [float(k) for k in range(N)]
    assert [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in states][1] == \
        5_000_000                                   # header stamps k / 200 Hz, untouched
    imus = [deserialize_message(p, Imu) for _t, p in got[2]]
    assert imus[-1].linear_acceleration.z == pytest.approx(9.81 + (N - 1) * 1e-3)
    assert deserialize_message(got[3][0][1], String).data == '<robot name="test"/>'  # latched
    log_times = [t for t, _p in got[1]]
    assert log_times == sorted(log_times) and started_ns <= log_times[0] <= time.time_ns()

    os.kill(view.proc.pid, signal.SIGINT)
    assert view.proc.wait(timeout=20) == 0
    assert f'ws://127.0.0.1:{port}: relayed=' in procs.log_text('view')


def _relay_subscription(node, name: str):
    """The QoS of the relay's subscription to `name`, or None."""
    for info in node.get_subscriptions_info_by_topic(name):
        if info.node_name == 'foxglove_relay':
            return info.qos_profile
    return None


def _wait(ws, cond, timeout: float = 30.0) -> bool:
    """Wait for cond() reading (and dropping) frames 50 ms at a time."""
    deadline = time.monotonic() + timeout
    while not cond() and time.monotonic() < deadline:
        try:
            ws.recv(timeout=0.05)
        except TimeoutError:
            pass
    return cond()


def test_by_default_the_relay_subscribes_best_effort_only_while_a_client_watches(
        procs, ros_context):
    import rclpy
    from rclpy.qos import ReliabilityPolicy
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState

    watcher = rclpy.create_node('graph_watch', namespace='/flexarm', context=ros_context)
    port = _free_port()
    view = procs.start('view', _view_argv(port))
    procs.start('talker', [sys.executable, TALKER, '100000', '200'])
    topic = '/flexarm/joint_states'
    try:
        with _connect(port, view) as ws:
            channels = _advertised(ws, TOPICS)
            assert _relay_subscription(watcher, topic) is None      # nobody watching yet
            _subscribe(ws, channels, TOPICS[:2])   # the talker waits for both streams
            assert _wait(ws, lambda: _relay_subscription(watcher, topic) is not None)
            assert _relay_subscription(watcher, topic).reliability == \
                ReliabilityPolicy.BEST_EFFORT
            states = []
            deadline = time.monotonic() + 30
            while len(states) < 50 and time.monotonic() < deadline:
                frame = ws.recv(timeout=max(0.1, deadline - time.monotonic()))
                if isinstance(frame, bytes) and frame[0] == 0x01 and \
                        struct.unpack_from('<I', frame, 1)[0] == 1:
                    states.append(deserialize_message(frame[13:], JointState))
            ks = [m.position[0] for m in states]
            assert len(ks) == 50 and ks == sorted(set(ks))          # in order, no repeats
            assert all(list(m.position) == [k, -k] for m, k in zip(states, ks))
            ws.send(json.dumps({'op': 'unsubscribe', 'subscriptionIds': [1, 2]}))
            assert _wait(ws, lambda: _relay_subscription(watcher, topic) is None)
    finally:
        watcher.destroy_node()
    os.kill(view.proc.pid, signal.SIGTERM)
    assert view.proc.wait(timeout=20) == 0


def test_a_busy_port_is_a_one_line_error_with_exit_code_2(procs):
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        port = s.getsockname()[1]
        view = procs.start('view', [sys.executable, '-m', 'flexarm_nodes.cli.main', 'view',
                                    '--port', str(port)])
        assert view.proc.wait(timeout=60) == 2
    lines = [ln for ln in procs.log_text('view').splitlines() if ln.strip()]
    assert any(ln.startswith(f'foxglove_relay: cannot listen on 127.0.0.1:{port} (')
               for ln in lines)
    assert 'Traceback' not in procs.log_text('view')
