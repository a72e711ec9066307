"""`flexarm param` and `flexarm topic` against a live node (no ros2cli needed)."""
from __future__ import annotations

import threading

import pytest

from flexarm_nodes.cli.main import main

pytestmark = pytest.mark.ros


@pytest.fixture
def live_node(ros_context):
    """/flexarm/cli_target: a `gain` parameter in [0, 10] (rejects others), a read-only
    `robot`, and std_msgs/String on /flexarm/chatter at 20 Hz; spun in a thread."""
    from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor, SetParametersResult
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.node import Node
    from std_msgs.msg import String

    node = Node('cli_target', namespace='/flexarm', context=ros_context)
    node.declare_parameter('gain', 1.5, ParameterDescriptor(
        description='loop gain [1]', floating_point_range=[
            FloatingPointRange(from_value=0.0, to_value=10.0)]))
    node.declare_parameter('robot', 'tudora3', ParameterDescriptor(read_only=True))

    def on_set(params):
        for p in params:
            if p.name == 'gain' and p.value == 7.0:
                return SetParametersResult(successful=False, reason='gain 7 is unlucky')
        return SetParametersResult(successful=True)
    node.add_on_set_parameters_callback(on_set)
    pub = node.create_publisher(String, 'chatter', 10)
    node.create_timer(0.05, lambda: pub.publish(String(data='hello')))
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    thread = threading.Thread(target=ex.spin, daemon=True)
    thread.start()
    try:
        yield node
    finally:
        ex.shutdown()
        thread.join(timeout=10)
        node.destroy_node()


def test_param_list_get_describe_set(live_node, capsys):
    assert main(['param', 'list', '/flexarm/cli_target']) == 0
    out = capsys.readouterr().out.split()
    assert 'gain' in out and 'robot' in out
    assert main(['param', 'get', '/flexarm/cli_target', 'gain']) == 0
    assert capsys.readouterr().out.strip() == '1.5'
    assert main(['param', 'describe', '/flexarm/cli_target', 'gain']) == 0
    text = capsys.readouterr().out
    assert 'loop gain [1]' in text and 'Max value: 10' in text and 'Type: double' in text
    assert main(['param', 'set', '/flexarm/cli_target', 'gain', '2.5']) == 0
    capsys.readouterr()
    assert live_node.get_parameter('gain').value == 2.5
    assert main(['param', 'set', '/flexarm/cli_target', 'gain', '7.0']) == 1
    assert 'gain 7 is unlucky' in capsys.readouterr().err
    assert main(['param', 'set', '/flexarm/cli_target', 'robot', 'x']) == 1
    assert 'read-only' in capsys.readouterr().err.lower()


def test_param_on_a_missing_node_exits_2_with_one_line(ros_context, capsys):
    assert main(['param', 'get', '/flexarm/nobody', 'x', '--timeout', '1']) == 2
    err = capsys.readouterr().err
    assert err.startswith('flexarm param: /flexarm/nobody/get_parameters: no such service') \
        and err.count('\n') == 1


def test_topic_list_echo_hz(live_node, capsys):
    assert main(['topic', 'list', '--wait', '2']) == 0
    assert '/flexarm/chatter [std_msgs/msg/String]' in capsys.readouterr().out
    assert main(['topic', 'echo', '/flexarm/chatter', '-n', '2', '--timeout', '20']) == 0
    out = capsys.readouterr().out
    assert out.count("data: hello") == 2 and out.count('---') == 2
    assert main(['topic', 'hz', '/flexarm/chatter', '--duration', '2.5', '--timeout', '20']) \
        == 0
    assert 'average rate' in capsys.readouterr().out


@pytest.mark.parametrize('argv, text', [
    (['topic', 'echo'], 'TOPIC missing'),
    (['topic', 'hz', '/x', '--window', '1'], '--window 1'),
    (['param', 'set', '/n', 'gain'], 'VALUE missing'),
    (['param', 'get', '/n', 'a', '--timeout', 'nan'], '--timeout nan'),
])
def test_bad_arguments_exit_2_with_one_line(argv, text, capsys):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert text in err and err.count('\n') == 1
