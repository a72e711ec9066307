"""The Foxglove relay core over a real WebSocket on loopback (no ROS graph): channels
advertised with their ros2msg schemas, demand follows client subscriptions, bytes and log
times pass untouched, one-line errors for a bad endpoint."""
from __future__ import annotations

import json
import socket
import struct

import pytest
from websockets.sync.client import connect

from flexarm_nodes.bag.msgdefs import message_definition
from flexarm_nodes.bag.recording import TopicFilter
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.view.relay import (
    FoxgloveRelay,
    check_endpoint,
    exposure_warning,
    is_loopback,
    ws_url,
)

SUBPROTOCOL = 'foxglove.sdk.v1'
JOINT_STATE = 'sensor_msgs/msg/JointState'


@pytest.fixture
def relay():
    r = FoxgloveRelay(port=0, topic_filter=TopicFilter('', 'ignored'))
    try:
        yield r
    finally:
        r.close()


def _client(relay):
    return connect(relay.url, subprotocols=[SUBPROTOCOL], open_timeout=10)


def _json_until(ws, op: str) -> dict:
    while True:
        frame = ws.recv(timeout=10)
        if isinstance(frame, str) and json.loads(frame)['op'] == op:
            return json.loads(frame)


def _wait_demand(ws, relay, expected: set[str]) -> set[str]:
    """Read (and drop) frames, 50 ms at a time, until the demand is `expected` (10 s)."""
    for _ in range(200):
        if relay.demanded() == expected:
            break
        try:
            ws.recv(timeout=0.05)
        except TimeoutError:
            pass
    return relay.demanded()


@pytest.mark.parametrize('host, loopback', [('127.0.0.1', True), ('127.3.2.1', True),
                                            ('localhost', True), ('::1', True),
                                            ('[::1]', True), ('0.0.0.0', False),
                                            ('192.168.10.2', False), ('robot.lan', False)])
def test_only_loopback_hosts_pass_without_a_warning(host, loopback):
    assert is_loopback(host) is loopback
    warning = exposure_warning(host)
    assert (warning is None) is loopback
    if warning:
        assert warning.startswith(f'--host {host}: ') and 'authentication' in warning


def test_bad_endpoints_are_one_line_config_errors():
    with pytest.raises(ConfigError, match=r'^--port 70000: out of range \[0, 65535\]'):
        check_endpoint('127.0.0.1', 70000)
    with pytest.raises(ConfigError, match=r'^--port -1: '):
        check_endpoint('127.0.0.1', -1)
    with pytest.raises(ConfigError, match=r'^--host: empty'):
        check_endpoint('', 8765)


def test_a_busy_port_is_a_config_error_naming_host_and_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        s.listen()
        port = s.getsockname()[1]
        with pytest.raises(ConfigError) as err:
            FoxgloveRelay(port=port)
    assert str(err.value).startswith(f'cannot listen on 127.0.0.1:{port} (')
    assert 'in use' in str(err.value) and '\n' not in str(err.value)


def test_port_zero_takes_a_free_port(relay):
    assert relay.port > 0 and relay.url == f'ws://127.0.0.1:{relay.port}'
    assert ws_url('::1', 8765) == 'ws://[::1]:8765'


def test_topic_selection_skips_hidden_excluded_and_known_topics(relay):
    assert relay.wants('/flexarm/joint_states')
    assert not relay.wants('/flexarm/_hidden/x')
    assert not relay.wants('/flexarm/ignored')
    relay.add_topic('/flexarm/joint_states', JOINT_STATE)
    assert not relay.wants('/flexarm/joint_states')


def test_channel_is_advertised_with_the_ros2msg_schema_and_relays_bytes_on_demand(relay):
    relay.add_topic('/flexarm/joint_states', JOINT_STATE)
    relay.add_topic('/flexarm/status', 'diagnostic_msgs/msg/DiagnosticArray')
    assert relay.demanded() == set()
    payload = b'\x00\x01\x00\x00' + bytes(range(40))
    with _client(relay) as ws:
        assert ws.subprotocol == SUBPROTOCOL
        channels = {c['topic']: c for c in _json_until(ws, 'advertise')['channels']}
        ch = channels['/flexarm/joint_states']
        assert (ch['schemaName'], ch['schemaEncoding'], ch['encoding']) == \
            (JOINT_STATE, 'ros2msg', 'cdr')
        assert ch['schema'] == message_definition(JOINT_STATE)
        assert relay.demanded() == set()          # connected, not subscribed: no demand

        ws.send(json.dumps({'op': 'subscribe',
                            'subscriptions': [{'id': 5, 'channelId': ch['id']}]}))
        assert _wait_demand(ws, relay, {'/flexarm/joint_states'}) == {'/flexarm/joint_states'}
        relay.log('/flexarm/joint_states', payload, 1_234_567_890_123)
        relay.log('/flexarm/status', b'\x00\x01\x00\x00nobody', 1)   # not subscribed
        frame = ws.recv(timeout=10)
        assert isinstance(frame, bytes) and frame[0] == 0x01
        assert struct.unpack_from('<IQ', frame, 1) == (5, 1_234_567_890_123)
        assert frame[13:] == payload

        ws.send(json.dumps({'op': 'unsubscribe', 'subscriptionIds': [5]}))
        assert _wait_demand(ws, relay, set()) == set()
    assert relay.stats['/flexarm/joint_states'].count == 1
    assert relay.stats['/flexarm/joint_states'].bytes == len(payload)
    assert relay.relayed == 2


def test_known_topics_are_advertised_before_the_first_client_connects():
    relay = FoxgloveRelay(port=0, topic_filter=TopicFilter('', 'ignored'), known_topics={
        '/flexarm/joint_states': JOINT_STATE, '/flexarm/ignored': JOINT_STATE,
        '/flexarm/missing': 'no_such_pkg/msg/Nothing'})
    try:
        assert set(relay.channels) == {'/flexarm/joint_states'}
        assert list(relay.unavailable) == ['/flexarm/missing']
        assert "'no_such_pkg' not found" in relay.unavailable['/flexarm/missing']
        with _client(relay) as ws:
            first = _json_until(ws, 'advertise')
        assert [c['topic'] for c in first['channels']] == ['/flexarm/joint_states']
    finally:
        relay.close()


def test_queued_messages_go_out_in_order_at_flush_and_overflow_is_counted(relay, monkeypatch):
    from flexarm_nodes.view import relay as relay_module

    relay.add_topic('/flexarm/joint_states', JOINT_STATE)
    monkeypatch.setattr(relay_module, 'MAX_PENDING', 3)
    with _client(relay) as ws:
        ch = _json_until(ws, 'advertise')['channels'][0]
        ws.send(json.dumps({'op': 'subscribe',
                            'subscriptions': [{'id': 1, 'channelId': ch['id']}]}))
        assert _wait_demand(ws, relay, {'/flexarm/joint_states'})
        for k in range(5):
            relay.queue('/flexarm/joint_states', bytes([0, 1, 0, 0, k]), 100 + k)
        assert relay.relayed == 0 and relay.dropped == 2
        assert relay.flush() == 3 and relay.flush() == 0
        frames = [ws.recv(timeout=10) for _ in range(3)]
    assert [struct.unpack_from('<Q', f, 5)[0] for f in frames] == [100, 101, 102]
    assert [f[-1] for f in frames] == [0, 1, 2] and relay.relayed == 3
