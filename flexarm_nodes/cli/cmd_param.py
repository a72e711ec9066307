"""`flexarm param list|get|set|describe NODE [NAME] [VALUE]`: a node's parameters, for pip
installs without ros2cli (over rclpy's parameter services, like `ros2 param`).

VALUE is read as YAML, as `ros2 param set` does: `true`, `3`, `0.5`, `[1.0, 2.0]`, `abc`. A
rejected set prints the node's reason and exits 1; a node that does not answer exits 2.
"""
from __future__ import annotations

import argparse
import math
import sys

import yaml

from flexarm_nodes.errors import ConfigError

ACTIONS = ('list', 'get', 'set', 'describe')
_TYPES = {1: 'bool', 2: 'integer', 3: 'double', 4: 'string', 5: 'byte array',
          6: 'bool array', 7: 'integer array', 8: 'double array', 9: 'string array'}


def register(sub) -> None:
    p = sub.add_parser('param', help="a node's parameters (list, get, set, describe)",
                       description=__doc__.splitlines()[0])
    p.add_argument('action', choices=ACTIONS, metavar='ACTION',
                   help='list | get | set | describe')
    p.add_argument('node', metavar='NODE', help='node name, e.g. /flexarm/plant_sim')
    p.add_argument('name', nargs='?', default='', metavar='NAME', help='parameter name')
    p.add_argument('value', nargs='?', default=None, metavar='VALUE',
                   help='new value (set), YAML: true, 3, 0.5, [1.0, 2.0], text')
    p.add_argument('--timeout', type=float, default=5.0, metavar='S',
                   help='wait up to S s for the node (default 5)')
    p.set_defaults(func=run)


def parse_value(text: str):
    """The Python value of a command-line VALUE (YAML scalar or flat list)."""
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        value = text
    if value is None:
        raise ConfigError(f'value {text!r}: empty')
    if isinstance(value, list):
        kinds = {type(v) for v in value}
        if len(kinds) > 1 and kinds != {int, float}:
            raise ConfigError(f'value {text!r}: a list must hold one type')
        if kinds == {int, float}:
            value = [float(v) for v in value]
    elif not isinstance(value, bool | int | float | str):
        raise ConfigError(f'value {text!r}: expected a scalar or a flat list')
    return value


def _check(args: argparse.Namespace) -> None:
    if not (args.timeout > 0 and math.isfinite(args.timeout)):
        raise ConfigError(f'--timeout {args.timeout}: must be > 0 s')
    if args.action in ('get', 'set', 'describe') and not args.name:
        raise ConfigError(f'param {args.action}: NAME missing')
    if args.action == 'set' and args.value is None:
        raise ConfigError('param set: VALUE missing')
    if args.action in ('list', 'get', 'describe') and args.value is not None:
        raise ConfigError(f'param {args.action}: unexpected VALUE {args.value!r}')
    if args.action == 'list' and args.name:
        raise ConfigError(f'param list: unexpected NAME {args.name!r}')


def describe_text(d) -> str:
    """Lines of a ParameterDescriptor, as `ros2 param describe` shows them."""
    lines = [f'Parameter name: {d.name}', f'  Type: {_TYPES.get(d.type, "not set")}']
    if d.description:
        lines.append(f'  Description: {d.description}')
    lines.append('  Constraints:')
    if d.read_only:
        lines.append('    Read only: true')
    for r in d.floating_point_range:
        lines.append(f'    Min value: {r.from_value:g}')
        lines.append(f'    Max value: {r.to_value:g}')
    for r in d.integer_range:
        lines.append(f'    Min value: {r.from_value}')
        lines.append(f'    Max value: {r.to_value}')
    if d.additional_constraints:
        lines.append(f'    {d.additional_constraints}')
    return '\n'.join(lines)


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.cli.ros_client import node_name

    _check(args)
    target = node_name(args.node)
    value = parse_value(args.value) if args.action == 'set' else None
    from rcl_interfaces.srv import (
        DescribeParameters,
        GetParameters,
        ListParameters,
        SetParameters,
    )
    from rclpy.parameter import Parameter, parameter_value_to_python

    from flexarm_nodes.cli.ros_client import call, cli_node

    with cli_node('param') as (node, spin_until):
        def ask(kind, suffix, request):
            return call(node, spin_until, kind, f'{target}/{suffix}', request, args.timeout)

        if args.action == 'list':
            res = ask(ListParameters, 'list_parameters', ListParameters.Request())
            for name in sorted(res.result.names):
                print(name)
            return 0
        if args.action == 'get':
            res = ask(GetParameters, 'get_parameters', GetParameters.Request(names=[args.name]))
            if not res.values or res.values[0].type == 0:
                raise ConfigError(f'{target}: no parameter {args.name!r}')
            print(parameter_value_to_python(res.values[0]))
            return 0
        if args.action == 'describe':
            res = ask(DescribeParameters, 'describe_parameters',
                      DescribeParameters.Request(names=[args.name]))
            if not res.descriptors or res.descriptors[0].type == 0:
                raise ConfigError(f'{target}: no parameter {args.name!r}')
            print(describe_text(res.descriptors[0]))
            return 0
        msg = Parameter(args.name, value=value).to_parameter_msg()
        res = ask(SetParameters, 'set_parameters', SetParameters.Request(parameters=[msg]))
        result = res.results[0]
        if not result.successful:
            print(f'flexarm param set: {target} {args.name}: rejected: {result.reason}',
                  file=sys.stderr)
            return 1
        print(f'{target} {args.name} = {value!r}')
        return 0
