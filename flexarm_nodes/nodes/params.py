"""Declared, validated node parameters (type, default, unit, range, read-only).

A node describes its parameters as a tuple of :class:`ParamSpec` built in a function (no
module-level dicts) and calls :func:`declare_all`. The validation callback is registered
*before* declaring, so startup values (``-p`` or YAML) are validated too (DESIGN §8); a bad
startup value raises ConfigError naming the parameter, the value and the accepted range.
``ros2 param describe`` shows description, unit, range and read-only flag.
"""
from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

from flexarm_nodes.errors import ConfigError


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter.

    default: its type fixes the parameter type (float, int, bool, str, list of those).
    unit: SI unit shown in the description ('' for none).
    low/high: inclusive numeric range (None: unbounded on that side).
    choices: accepted strings for a str parameter.
    check: extra validation, returns a reason string for a bad value, None if fine.
    read_only: cannot change after start.
    array_type: element type ('double', 'integer', 'string', 'bool') of a list parameter whose
        default is empty (rclpy cannot infer it from []); unset → value [].
    """

    name: str
    default: Any
    description: str
    unit: str = ''
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None
    read_only: bool = False
    check: Callable[[Any], str | None] | None = None
    array_type: str | None = None

    def range_text(self) -> str:
        if self.choices:
            return 'one of ' + ', '.join(self.choices)
        if self.low is None and self.high is None:
            return 'any'
        lo = '-inf' if self.low is None else f'{self.low:g}'
        hi = 'inf' if self.high is None else f'{self.high:g}'
        return f'[{lo}, {hi}]'

    def reason(self, value: Any) -> str | None:
        """Why `value` is not acceptable, or None."""
        kind = type(self.default)
        if value is None and isinstance(self.default, list):
            value = []
        if kind is float and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)
        wrong_type = kind in (float, int) and (not isinstance(value, kind)
                                              or isinstance(value, bool))
        if wrong_type or (kind is bool and not isinstance(value, bool)):
            return f'{self.name} = {value!r}: expected {kind.__name__}'
        if isinstance(value, float) and not math.isfinite(value):
            return f'{self.name} = {value!r}: must be finite ({self.range_text()})'
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if (self.low is not None and value < self.low) or \
                    (self.high is not None and value > self.high):
                return f'{self.name} = {value!r} out of range {self.range_text()}' + (
                    f' {self.unit}' if self.unit else '')
        if self.choices is not None and value not in self.choices:
            return f'{self.name} = {value!r}: expected {self.range_text()}'
        if self.check is not None:
            why = self.check(value)
            if why:
                return f'{self.name} = {value!r}: {why}'
        return None


def _descriptor(spec: ParamSpec):
    from rcl_interfaces.msg import ParameterDescriptor

    unit = f' [{spec.unit}]' if spec.unit else ''
    desc = ParameterDescriptor(
        description=f'{spec.description}{unit}; range {spec.range_text()}',
        read_only=spec.read_only)
    if spec.choices:
        desc.additional_constraints = 'one of: ' + ', '.join(spec.choices)
    return desc


def _as_declared(spec: ParamSpec | None, param):
    """`param` with integer values turned into floats when `spec` is a float (or float
    list) parameter; anything else unchanged."""
    if spec is None:
        return param
    from rclpy.parameter import Parameter

    default, value = spec.default, param.value
    if isinstance(default, float) and param.type_ == Parameter.Type.INTEGER:
        return Parameter(param.name, Parameter.Type.DOUBLE, float(value))
    floats = spec.array_type == 'double' or (
        isinstance(default, list) and bool(default) and isinstance(default[0], float))
    if floats and param.type_ == Parameter.Type.INTEGER_ARRAY:
        return Parameter(param.name, Parameter.Type.DOUBLE_ARRAY, [float(v) for v in value])
    return param


def _normalise(spec: ParamSpec, value: Any) -> Any:
    if value is None and isinstance(spec.default, list):
        return []
    if isinstance(spec.default, float) and isinstance(value, int) and \
            not isinstance(value, bool):
        return float(value)
    if isinstance(value, (list, tuple)):
        return list(value)
    return value


def declare_all(node, specs: Sequence[ParamSpec],
                on_change: Callable[[dict[str, Any]], None] | None = None) -> dict[str, Any]:
    """Declare `specs` on `node` with validation; return {name: startup value}.

    Runtime changes are validated against the same specs; a rejected change returns the reason
    (``ros2 param set`` prints it). Accepted changes are passed to `on_change`.
    Raises ConfigError for an invalid startup value.
    """
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.exceptions import InvalidParameterValueException

    by_name = {s.name: s for s in specs}
    startup = {'done': False}

    def callback(params):
        changed = {}
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            if spec.read_only and startup['done']:
                return SetParametersResult(successful=False,
                                           reason=f'{p.name} is read-only')
            why = spec.reason(p.value)
            if why:
                return SetParametersResult(successful=False, reason=why)
            changed[p.name] = _normalise(spec, p.value)
        if startup['done'] and on_change and changed:
            try:
                on_change(changed)
            except (ValueError, ConfigError) as err:
                return SetParametersResult(successful=False, reason=str(err))
        return SetParametersResult(successful=True)

    node.add_on_set_parameters_callback(callback)
    # `-p sensor_rate:=1000` and `ros2 param set … 1000` give integers: a float parameter
    # takes them as the float they mean (rclpy alone refuses the type)
    node.add_pre_set_parameters_callback(
        lambda params: [_as_declared(by_name.get(p.name), p) for p in params])
    overrides = getattr(node, '_parameter_overrides', None)   # rclpy has no public hook for
    if isinstance(overrides, dict):                            # the overrides at declaration
        for name, param in list(overrides.items()):
            overrides[name] = _as_declared(by_name.get(name), param)
    values = {}
    for spec in specs:
        try:
            default = spec.default
            if isinstance(default, list) and not default and spec.array_type:
                from rclpy.parameter import Parameter

                default = getattr(Parameter.Type, f'{spec.array_type.upper()}_ARRAY')
            param = node.declare_parameter(spec.name, default, _descriptor(spec))
        except InvalidParameterValueException as err:
            raise ConfigError(_one_line(err, spec)) from None
        except Exception as err:  # type mismatch of an override, e.g. a str for a float
            raise ConfigError(f'parameter {spec.name}: {err}'.splitlines()[0]) from None
        values[spec.name] = _normalise(spec, param.value)
    startup['done'] = True
    return values


def _one_line(err: Exception, spec: ParamSpec) -> str:
    """The validation reason out of rclpy's InvalidParameterValueException text
    ('Invalid parameter value (…) for parameter. Reason: <reason>: <name>')."""
    text = str(err).splitlines()[0] if str(err) else ''
    at = text.lower().find('reason: ')
    if at < 0:
        return f'parameter {spec.name}: {text}'
    reason = text[at + len('reason: '):].strip()
    suffix = f': {spec.name}'
    if reason.endswith(suffix):
        reason = reason[:-len(suffix)]
    return reason


def thread_priority_param() -> ParamSpec:
    """The real-time scheduling request shared by the control-path nodes (runtime/realtime.py);
    applied by the process runner once every node of the process is built."""
    return ParamSpec('thread_priority', 0, 'SCHED_FIFO priority of every thread of this '
                     'process (0 = normal scheduling; needs CAP_SYS_NICE or an rtprio limit, '
                     'else a warning and normal scheduling)', '', 0, 99, read_only=True)
