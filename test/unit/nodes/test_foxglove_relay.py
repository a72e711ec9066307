"""The foxglove_relay node's own decisions: the exposure warning, the contract topics
advertised at start in the node's namespace, and the nice level of every thread."""
import subprocess
import sys

import pytest
from rclpy.parameter import Parameter

pytestmark = pytest.mark.ros     # the node imports rclpy


class FakeRelay:
    """Records what the node hands to FoxgloveRelay (no server)."""

    made: list = []

    def __init__(self, host, port, topic_filter, name, known_topics):
        self.host, self.port, self.known_topics = host, port, known_topics
        self.url = f'ws://{host}:{port}'
        self.unavailable, self.channels, self.types, self.stats = {}, {}, {}, {}
        self.relayed = self.dropped = 0
        FakeRelay.made.append(self)

    def wants(self, topic):
        return False

    def demanded(self):
        return set()

    def flush(self):
        return 0

    def close(self):
        pass


@pytest.fixture
def node_with(ros_context, monkeypatch):
    from flexarm_nodes.nodes import foxglove_relay

    monkeypatch.setattr(foxglove_relay, 'FoxgloveRelay', FakeRelay)
    monkeypatch.setattr(foxglove_relay, 'lower_priority', lambda n: None)
    nodes = []

    def make(**params):
        node = foxglove_relay.FoxgloveRelayNode(
            [Parameter(k, value=v) for k, v in params.items()], context=ros_context,
            namespace='/arm2')
        nodes.append(node)
        return node

    yield make
    for node in nodes:
        node.destroy_node()


def test_a_host_other_than_loopback_is_warned_about(node_with, capfd):
    node_with(host='0.0.0.0', port=0)
    err = capfd.readouterr().err
    assert '--host 0.0.0.0: the Foxglove server is reachable from other machines' in err
    node_with(host='127.0.0.1', port=0)
    assert 'reachable from other machines' not in capfd.readouterr().err


def test_the_contract_topics_are_known_in_the_nodes_namespace(node_with):
    node_with(port=0)
    known = FakeRelay.made[-1].known_topics
    assert known['/arm2/joint_states'] == 'sensor_msgs/msg/JointState'
    assert known['/arm2/status'] == 'diagnostic_msgs/msg/DiagnosticArray'
    assert known['/clock'] == 'rosgraph_msgs/msg/Clock'      # absolute names stay absolute
    assert not any(t.startswith('/flexarm/') for t in known)


def test_lower_priority_adds_to_the_nice_value_of_every_thread():
    code = '''
import os, threading
from flexarm_nodes.nodes.foxglove_relay import lower_priority
from flexarm_nodes.runtime.realtime import thread_ids
gate = threading.Event()
t = threading.Thread(target=gate.wait); t.start()
before = {tid: os.getpriority(os.PRIO_PROCESS, tid) for tid in thread_ids()}
lower_priority(3)
after = {tid: os.getpriority(os.PRIO_PROCESS, tid) for tid in thread_ids()}
gate.set(); t.join()
print(len(before), all(after[t] == min(19, before[t] + 3) for t in before))
'''
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=60)
    threads, all_lowered = out.stdout.split()
    assert int(threads) >= 2 and all_lowered == 'True', out.stderr
