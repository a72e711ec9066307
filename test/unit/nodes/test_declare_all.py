"""declare_all on a real rclpy node: startup values and runtime changes are validated."""
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.nodes.params import CheckedParameters, ParamSpec, declare_all

pytestmark = pytest.mark.ros


def _specs():
    return (ParamSpec('rate', 500.0, 'sample rate', unit='Hz', low=1.0, high=5000.0),
            ParamSpec('robot', 'piezo_link', 'robot name', read_only=True),
            ParamSpec('mode', 'off', 'law', choices=('off', 'on')))


def _node(ctx, overrides=()):
    from rclpy.node import Node
    from rclpy.parameter import Parameter

    class Checked(CheckedParameters, Node):
        pass

    return Checked('params_test', context=ctx,
                   parameter_overrides=[Parameter(k, value=v) for k, v in overrides])


@pytest.mark.parametrize('value, shown', [(0.1, '0.1'), (0, '0.0')])  # 0: an integer override
def test_startup_value_out_of_range_is_a_config_error(ros_context, value, shown):
    node = _node(ros_context, [('rate', value)])
    try:
        with pytest.raises(ConfigError, match=rf'rate = {shown} out of range \[1, 5000\] Hz'):
            declare_all(node, _specs())
    finally:
        node.destroy_node()


def test_runtime_changes_are_validated_and_reported(ros_context):
    from rclpy.parameter import Parameter

    node = _node(ros_context)
    seen = []
    try:
        values = declare_all(node, _specs(), on_change=seen.append)
        assert values == {'rate': 500.0, 'robot': 'piezo_link', 'mode': 'off'}
        bad = node.set_parameters([Parameter('mode', value='fast')])[0]
        assert not bad.successful and 'one of off, on' in bad.reason
        ok = node.set_parameters([Parameter('rate', value=1000.0)])[0]
        assert ok.successful and seen == [{'rate': 1000.0}]
        ro = node.set_parameters([Parameter('robot', value='tudora3')])[0]
        assert not ro.successful
        desc = node.describe_parameter('rate')
        assert '[Hz]' in desc.description and '[1, 5000]' in desc.description
    finally:
        node.destroy_node()


def test_integers_for_float_parameters_are_taken_as_floats(ros_context):
    """`-p rate:=1000` (an INTEGER override) and `ros2 param set … 2000` (an INTEGER set) on a
    float parameter: taken as 1000.0 / 2000.0, still range-checked."""
    from rclpy.parameter import Parameter

    specs = _specs() + (ParamSpec('gains', [0.5, 0.5], 'gains'),
                        ParamSpec('count', 3, 'an integer parameter stays integer'))
    node = _node(ros_context, [('rate', 1000), ('gains', [1, 2])])
    try:
        values = declare_all(node, specs)
        assert values['rate'] == 1000.0 and isinstance(values['rate'], float)
        assert values['gains'] == [1.0, 2.0]
        assert node.get_parameter('rate').type_ == Parameter.Type.DOUBLE
        ok = node.set_parameters([Parameter('rate', value=2000)])[0]
        assert ok.successful and node.get_parameter('rate').value == 2000.0
        bad = node.set_parameters([Parameter('rate', value=9000)])[0]
        assert not bad.successful and '[1, 5000]' in bad.reason
        wrong = node.set_parameters([Parameter('count', value=2.5)])[0]
        assert not wrong.successful
    finally:
        node.destroy_node()



def test_descriptor_carries_the_range_and_a_plain_node_is_refused(ros_context):
    import rclpy

    node = _node(ros_context)
    try:
        declare_all(node, _specs() + (ParamSpec('count', 3, 'count', '', 1, 9),))
        rate = node.describe_parameter('rate').floating_point_range[0]
        assert (rate.from_value, rate.to_value) == (1.0, 5000.0)
        count = node.describe_parameter('count').integer_range[0]
        assert (count.from_value, count.to_value) == (1, 9)
        assert not node.describe_parameter('mode').floating_point_range
    finally:
        node.destroy_node()
    plain = rclpy.create_node('plain', context=ros_context)
    try:
        with pytest.raises(TypeError, match='CheckedParameters'):
            declare_all(plain, _specs())
    finally:
        plain.destroy_node()
