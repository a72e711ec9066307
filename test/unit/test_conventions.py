"""Conventions enforced across the whole package (like python-control's kwargs_test): the
ROS-free cores, topic names only from the wire contract, and one declarative source per node
parameter (unit, range, default = the core's default)."""
from __future__ import annotations

import ast
import dataclasses
import math
from pathlib import Path

import pytest

import flexarm_nodes
from flexarm_nodes.parameters import param

PACKAGE = Path(flexarm_nodes.__file__).parent
CORES = ('models', 'sim', 'control', 'estimation', 'planning', 'bag', 'metrics', 'scenarios',
         'view', 'offline', 'identification')
ROS_MODULES = ('rclpy', 'rcl_interfaces', 'rosidl_runtime_py')
# topics that are not contract topics: a bag's recorded topics, discovered ones
FREE_TOPICS = {('nodes/player.py', '__init__'): "a bag's recorded topic names",
               ('nodes/recorder.py', '_subscribe'): 'topics discovered in the graph',
               ('nodes/foxglove_relay.py', '_subscribe'): 'topics discovered in the graph',
               ('cli/cmd_topic.py', 'run'): 'the topic a user names on the command line'}


def _node_classes():
    from flexarm_nodes.nodes.estimator import EstimatorNode
    from flexarm_nodes.nodes.mpc_planner import MpcPlannerNode
    from flexarm_nodes.nodes.plant_sim import PlantSim
    from flexarm_nodes.nodes.velocity_controller import VelocityControllerNode
    from flexarm_nodes.nodes.vibration_damping import VibrationDampingNode

    return (PlantSim, VelocityControllerNode, VibrationDampingNode, EstimatorNode,
            MpcPlannerNode)


def _all_node_classes():
    from flexarm_nodes.nodes.foxglove_relay import FoxgloveRelayNode
    from flexarm_nodes.nodes.player import Player
    from flexarm_nodes.nodes.recorder import Recorder

    return (*_node_classes(), Player, Recorder, FoxgloveRelayNode)


def _sources(cls):
    return (*cls.core_settings, cls.node_settings)


def _rows(cls):
    from flexarm_nodes.nodes.params import source_specs

    return source_specs(_sources(cls))


def _modules(*parts: str):
    for part in parts:
        yield from sorted((PACKAGE / part).rglob('*.py'))


def _top_level():
    return sorted(PACKAGE.glob('*.py'))


@pytest.mark.parametrize('core', (*CORES, '(top level)'))
def test_no_core_package_imports_ros(core):
    """models … scenarios and the package's top-level modules (parameters.py: the settings
    metadata the cores use) never import ROS."""
    offenders = []
    for path in (_top_level() if core == '(top level)' else _modules(core)):
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ''] if isinstance(node, ast.ImportFrom) else []
            offenders += [f'{path.relative_to(PACKAGE)}:{node.lineno} imports {n}'
                          for n in names if n.split('.')[0] in ROS_MODULES]
    assert not offenders


def _topic_names(fn: ast.AST) -> set[str]:
    """Names assigned from topic(...) inside `fn`."""
    def is_topic(value: ast.AST) -> bool:
        return isinstance(value, ast.Call) and getattr(value.func, 'id', '') == 'topic'

    out = set()
    for node in ast.walk(fn):
        if not isinstance(node, ast.Assign):
            continue
        for target in node.targets:
            if isinstance(target, ast.Name) and is_topic(node.value):
                out.add(target.id)
            elif isinstance(target, ast.Tuple) and isinstance(node.value, ast.Tuple):
                out |= {t.id for t, v in zip(target.elts, node.value.elts)
                        if isinstance(t, ast.Name) and is_topic(v)}
    return out


def _from_contract(arg: ast.AST, specs: set[str]) -> bool:
    """`topic(key).name` or `spec.name` with spec = topic(key)."""
    if not (isinstance(arg, ast.Attribute) and arg.attr == 'name'):
        return False
    v = arg.value
    return (isinstance(v, ast.Call) and getattr(v.func, 'id', '') == 'topic') or \
        (isinstance(v, ast.Name) and v.id in specs)


def test_no_log_call_uses_rclpys_throttle():
    """rclpy's throttle_duration_sec inspects the caller's source on every call (≈ 2 ms, the
    whole 500 Hz period); nodes throttle with FlexarmNode.warn_throttled instead."""
    offenders = [f'{path.relative_to(PACKAGE)}:{call.lineno}'
                 for path in _modules('.')
                 for call in ast.walk(ast.parse(path.read_text()))
                 if isinstance(call, ast.Call) and any(
                     k.arg in ('throttle_duration_sec', 'skip_first', 'once')
                     for k in call.keywords)]
    assert offenders == []


def test_every_topic_name_comes_from_the_wire_contract():
    offenders = []
    for path in _modules('.'):
        tree = ast.parse(path.read_text())
        for fn in ast.walk(tree):
            if not isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef)):
                continue
            specs = _topic_names(fn)
            for call in ast.walk(fn):
                if not (isinstance(call, ast.Call) and getattr(call.func, 'attr', '') in
                        ('create_publisher', 'create_subscription')):
                    continue
                where = (str(path.relative_to(PACKAGE)), fn.name)
                if len(call.args) < 2 or _from_contract(call.args[1], specs) or \
                        where in FREE_TOPICS:
                    continue
                offenders.append(f'{where[0]}:{call.lineno} ({fn.name})')
    assert not offenders


@pytest.mark.parametrize('cls', _all_node_classes(), ids=lambda c: c.__name__)
def test_every_numeric_parameter_has_a_unit_or_is_marked_unitless(cls):
    numeric = [r for r in _rows(cls)
               if isinstance(r.default, (int, float)) and not isinstance(r.default, bool)
               or r.array_type in ('double', 'integer')]
    assert numeric
    assert [r.name for r in numeric if r.unit is None] == []


def _core_default(source, row):
    cls = source[0] if isinstance(source, tuple) else source
    f = next(f for f in dataclasses.fields(cls) if f.name == row.field)
    value = f.default if f.default is not dataclasses.MISSING else f.default_factory()
    if isinstance(value, tuple):
        return value[0] if isinstance(row.default, (int, float)) else list(value)
    return value


def _declared_value(node, name: str):
    """The parameter's value; [] for an empty list (declared by type, value not set)."""
    from rclpy.exceptions import ParameterUninitializedException

    try:
        value = node.get_parameter(name).value
    except ParameterUninitializedException:
        return []
    return list(value) if isinstance(value, (list, tuple)) or hasattr(value, 'tolist') \
        else value


@pytest.mark.ros
def test_every_declared_default_is_the_core_default(ros_context, tmp_path):
    from flexarm_nodes.nodes.params import source_specs

    for cls in _node_classes():
        node = cls(context=ros_context)
        try:
            for source in _sources(cls):
                for row in source_specs((source,)):
                    declared = _declared_value(node, row.name)
                    assert declared == _core_default(source, row), (cls.__name__, row.name)
                    desc = node.describe_parameter(row.name)
                    assert desc.read_only == row.read_only, (cls.__name__, row.name)
        finally:
            node.destroy_node()


def _extended_controller():
    """velocity_controller with one float and one integer parameter added to its settings
    (and nowhere else)."""
    from flexarm_nodes.nodes.velocity_controller import (
        VelocityControllerNode,
        VelocityNodeSettings,
    )

    @dataclasses.dataclass(frozen=True)
    class Extended(VelocityNodeSettings):
        test_gain: float = dataclasses.field(default=2.5, metadata=param(
            'a gain added by the test', '1/s', low=0.5, high=7.0))
        test_count: int = dataclasses.field(default=3, metadata=param(
            'a count added by the test', 'samples', low=1, high=9))

    class ExtendedNode(VelocityControllerNode):
        node_settings = Extended

    return ExtendedNode


@pytest.mark.ros
def test_a_parameter_added_to_a_settings_class_is_declared_with_its_range(ros_context):
    """The `ros2 param describe` equivalent: the describe_parameters service, called from
    another node, shows the new field with its FloatingPointRange / IntegerRange; a runtime
    change out of range is refused with the field's reason."""
    import rclpy
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import DescribeParameters, SetParameters
    from rclpy.executors import SingleThreadedExecutor

    node = _extended_controller()(context=ros_context)
    client_node = rclpy.create_node('describer', context=ros_context)
    ex = SingleThreadedExecutor(context=ros_context)
    ex.add_node(node)
    ex.add_node(client_node)

    def call(srv, name, request):
        cli = client_node.create_client(srv, f'/velocity_controller/{name}')
        assert cli.wait_for_service(timeout_sec=30)
        fut = cli.call_async(request)
        ex.spin_until_future_complete(fut, timeout_sec=30)
        assert fut.done()
        return fut.result()

    try:
        got = call(DescribeParameters, 'describe_parameters', DescribeParameters.Request(
            names=['test_gain', 'test_count', 'acceleration_max'])).descriptors
        gain, count, accel = got
        assert '[1/s]' in gain.description and not gain.read_only
        rng = gain.floating_point_range[0]
        assert (rng.from_value, rng.to_value) == (0.5, 7.0)
        assert (count.integer_range[0].from_value, count.integer_range[0].to_value) == (1, 9)
        assert not accel.floating_point_range and 'rad/s²' in accel.description
        assert node.get_parameter('test_gain').value == 2.5
        bad = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=8.0)
        result = call(SetParameters, 'set_parameters', SetParameters.Request(
            parameters=[Parameter(name='test_gain', value=bad)])).results[0]
        assert not result.successful
        assert result.reason == 'test_gain = 8.0 out of range [0.5, 7] 1/s'
        ok = ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=7)
        result = call(SetParameters, 'set_parameters', SetParameters.Request(
            parameters=[Parameter(name='test_gain', value=ok)])).results[0]
        assert result.successful and node.settings.test_gain == 7.0
    finally:
        ex.shutdown()
        client_node.destroy_node()
        node.destroy_node()


def test_uniform_and_list_defaults_are_finite():
    for cls in _all_node_classes():
        for row in _rows(cls):
            if isinstance(row.default, float):
                assert math.isfinite(row.default), (cls.__name__, row.name)
