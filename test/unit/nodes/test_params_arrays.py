"""declare_all: list parameters with an empty default, and the one-line startup reason."""
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.nodes.params import CheckedParameters, ParamSpec, declare_all

pytestmark = pytest.mark.ros


def _node(ctx, overrides=()):
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    class Checked(CheckedParameters, Node):
        pass

    return Checked('params_arrays', context=ctx,
                   parameter_overrides=[Parameter(k, value=v) for k, v in overrides])


def _specs():
    return (ParamSpec('initial_q', [], 'start joints', 'rad', array_type='double'),
            ParamSpec('rate', 500.0, 'rate', 'Hz', 1.0, 5000.0))


def test_empty_default_array_is_an_empty_list_or_the_override(ros_context):
    node = _node(ros_context)
    try:
        assert declare_all(node, _specs())['initial_q'] == []
    finally:
        node.destroy_node()
    node = _node(ros_context, [('initial_q', [0.5, -0.25])])
    try:
        assert declare_all(node, _specs())['initial_q'] == [0.5, -0.25]
    finally:
        node.destroy_node()


def test_startup_rejection_is_just_the_reason(ros_context):
    node = _node(ros_context, [('rate', 0.0)])
    try:
        with pytest.raises(ConfigError) as info:
            declare_all(node, _specs())
        assert str(info.value) == 'rate = 0.0 out of range [1, 5000] Hz'
    finally:
        node.destroy_node()
