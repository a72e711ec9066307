"""FlexarmNode's lockstep answers and output guard."""
import numpy as np
import pytest

from flexarm_nodes.nodes.base import Answers

pytestmark = pytest.mark.ros     # nodes/base.py imports rclpy


class Pub:
    def __init__(self) -> None:
        self.sent = []

    def publish(self, msg) -> None:
        self.sent.append(msg)


def test_a_resent_stamp_is_answered_again_and_never_restepped():
    pub, answers = Pub(), Answers()
    assert not answers.answer(0)             # nothing computed yet: step it
    answers.publish(0, [(pub, 'tau_0')])
    assert answers.answer(0) and pub.sent == ['tau_0', 'tau_0']
    assert not answers.answer(2)             # a new stamp: step it
    answers.publish(2, [(pub, 'tau_2')])
    assert answers.answer(0)                 # older than the last step: dropped, not answered
    assert pub.sent == ['tau_0', 'tau_0', 'tau_2'] and answers.resends == 2


def test_output_guard_publishes_the_safe_value_and_counts(ros_context):
    from flexarm_nodes.nodes.velocity_controller import VelocityControllerNode

    node = VelocityControllerNode(context=ros_context)
    try:
        assert np.array_equal(node.finite_or([1.0, 2.0], [0.0, 0.0], 'τ'), [1.0, 2.0])
        assert np.array_equal(node.finite_or([np.nan, 2.0], [0.0, 0.0], 'τ'), [0.0, 0.0])
        assert node.nonfinite_outputs == 1 and 'non-finite τ' in node.events[-1]
        assert node.input_values()['nonfinite_outputs'] == 1
        assert node.exit_code is None and node.thread_priority == 0
        node.request_exit(3)
        node.request_exit(0)
        assert node.exit_code == 3           # the first request wins
    finally:
        node.destroy_node()


def test_diagnostic_status_is_the_latest_health_named_by_the_node(ros_context):
    from flexarm_msgs_py.values import Level
    from flexarm_nodes.nodes.base import robot_name
    from flexarm_nodes.nodes.velocity_controller import VelocityControllerNode

    node = VelocityControllerNode(context=ros_context, namespace='/arm2')
    try:
        first = node.diagnostic_status()
        assert first.name == '/arm2/velocity_controller: health'
        assert (first.level, first.message, first.hardware_id) == (Level.OK, 'starting',
                                                                   'tudora3')
        node.publish_status(0, Level.WARN, 'no joint_states', {'k': 1})
        node.publish_status(0, Level.ERROR, 'an event', {'event': 'x'}, health=False)
        d = node.diagnostic_status()
        assert (d.level, d.message, d.values['k']) == (Level.WARN, 'no joint_states', '1')
    finally:
        node.destroy_node()
    assert robot_name('/some/dir/my_arm.yaml') == 'my_arm' and robot_name('tudora3') == 'tudora3'
