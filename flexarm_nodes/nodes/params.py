"""Declared, validated node parameters (type, default, unit, range, read-only), generated from
settings dataclasses (flexarm_nodes/parameters.py: one declarative source per node).

:func:`declare_all` declares :class:`ParamSpec` rows — :func:`source_specs` makes them from a
node's settings classes, a :class:`SettingsSet` builds the settings objects back from the
values (nodes/base.py does both for every node). The validation callback is registered
*before* declaring, so startup values (``-p`` or YAML) are validated too; a bad startup value
raises ConfigError naming the parameter, the value and the accepted range (one line).
Descriptors carry the description with unit and range, the read-only flag and a real
FloatingPointRange / IntegerRange for scalar numbers (``ros2 param describe`` shows
min/max); a list keeps its range in the text and the validator. Nodes are
:class:`CheckedParameters`, so a rejected change answers with the spec's reason (before
rclpy's own descriptor checks).
"""
from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping, Sequence
from types import MappingProxyType
from typing import Any

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.parameters import ParamSpec, build, specs

__all__ = ['CheckedParameters', 'ParamSpec', 'SettingsSet', 'declare_all', 'source_specs']

INT64 = (-2**63, 2**63 - 1)


class CheckedParameters:
    """Mixin before rclpy's Node: parameter sets (API and the set_parameters services) are
    validated against the declared specs first, so the answer is the spec's reason ('x = 9 out
    of range [0, 5] Hz', 'robot is read-only') rather than rclpy's descriptor message."""

    _param_specs: Mapping[str, ParamSpec] = MappingProxyType({})

    def _spec_reason(self, params) -> str | None:
        for p in params:
            spec = self._param_specs.get(p.name)
            if spec is None:
                continue
            if spec.read_only:
                return f'{p.name} is read-only'
            why = spec.reason(_as_declared(spec, p).value)
            if why:
                return why
        return None

    def set_parameters(self, parameter_list):
        return [self.set_parameters_atomically([p]) for p in parameter_list]

    def set_parameters_atomically(self, parameter_list):
        from rcl_interfaces.msg import SetParametersResult

        why = self._spec_reason(parameter_list)
        if why:
            return SetParametersResult(successful=False, reason=why)
        return super().set_parameters_atomically(parameter_list)


def _descriptor(spec: ParamSpec):
    from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor

    unit = f' [{spec.unit}]' if spec.unit else ''
    desc = ParameterDescriptor(
        description=f'{spec.description}{unit}; range {spec.range_text()}',
        read_only=spec.read_only)
    if spec.choices:
        desc.additional_constraints = 'one of: ' + ', '.join(spec.choices)
    bounded = spec.low is not None or spec.high is not None
    if bounded and isinstance(spec.default, float):
        desc.floating_point_range = [FloatingPointRange(
            from_value=-math.inf if spec.low is None else float(spec.low),
            to_value=math.inf if spec.high is None else float(spec.high))]
    elif bounded and isinstance(spec.default, int) and not isinstance(spec.default, bool):
        desc.integer_range = [IntegerRange(
            from_value=INT64[0] if spec.low is None else int(spec.low),
            to_value=INT64[1] if spec.high is None else int(spec.high))]
    return desc


def _as_declared(spec: ParamSpec | None, param):
    """`param` with integer values turned into floats when `spec` is a float (or float
    list) parameter; anything else unchanged."""
    if spec is None or not spec.is_float:
        return param
    from rclpy.parameter import Parameter

    if isinstance(spec.default, float) and param.type_ == Parameter.Type.INTEGER:
        return Parameter(param.name, Parameter.Type.DOUBLE, float(param.value))
    if isinstance(spec.default, list) and param.type_ == Parameter.Type.INTEGER_ARRAY:
        return Parameter(param.name, Parameter.Type.DOUBLE_ARRAY,
                         [float(v) for v in param.value])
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


def declare_all(node: CheckedParameters, rows: Sequence[ParamSpec],
                on_change: Callable[[dict[str, Any]], None] | None = None) -> dict[str, Any]:
    """Declare `rows` on `node` with validation; return {name: startup value}.

    Runtime changes are validated against the same rows; a rejected change returns the
    reason (``ros2 param set`` prints it). Accepted changes are passed to `on_change`, which
    rejects them by raising ValueError (a ConfigError) with the reason.
    Raises ConfigError for an invalid startup value; TypeError if `node` does not check
    parameters (its class must derive from CheckedParameters).
    """
    from rcl_interfaces.msg import SetParametersResult
    from rclpy.parameter import Parameter

    if not isinstance(node, CheckedParameters):
        raise TypeError(f'{type(node).__name__}: declare_all needs a CheckedParameters node')
    by_name = {s.name: s for s in rows}
    clash = set(by_name) & set(node._param_specs)
    if clash or len(by_name) != len(rows):
        raise ConfigError(f'parameter declared twice: {", ".join(sorted(clash)) or rows}')
    node._param_specs = MappingProxyType({**node._param_specs, **by_name})
    startup = {'done': False}

    def callback(params):
        changed = {}
        for p in params:
            spec = by_name.get(p.name)
            if spec is None:
                continue
            why = spec.reason(p.value)    # startup values (runtime ones were checked first)
            if why:
                return SetParametersResult(successful=False, reason=why)
            changed[p.name] = _normalise(spec, p.value)
        if startup['done'] and on_change and changed:
            try:
                on_change(changed)
            except ValueError as err:      # ConfigError and the cores' config errors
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
            if name in by_name:
                overrides[name] = _as_declared(by_name[name], param)
                why = _override_reason(by_name[name], overrides[name])
                if why:          # before rclpy's range check, so the message is the spec's
                    raise ConfigError(why)
    values = {}
    for spec in rows:
        default = spec.default
        if isinstance(default, list) and not default and spec.array_type:
            default = getattr(Parameter.Type, f'{spec.array_type.upper()}_ARRAY')
        try:
            param = node.declare_parameter(spec.name, default, _descriptor(spec))
        except Exception as err:  # type mismatch of an override, e.g. a str for a float
            raise ConfigError(_one_line(err, spec)) from None
        values[spec.name] = _normalise(spec, param.value)
    startup['done'] = True
    return values


def _override_reason(spec: ParamSpec, param) -> str | None:
    from rclpy.parameter import Parameter

    if param.type_ == Parameter.Type.NOT_SET:
        return None
    return spec.reason(param.value)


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


# ---------------------------------------------------------------- settings classes
def _split(source) -> tuple[type, str | None]:
    return source if isinstance(source, tuple) else (source, None)


def source_specs(sources: Iterable) -> tuple[ParamSpec, ...]:
    """The parameter rows of settings classes (or (class, group) pairs), in order."""
    return tuple(row for s in sources for row in specs(*_split(s)))


class SettingsSet:
    """A node's settings objects, one per declared settings class, and the parameter values
    they were built from. Immutable: :meth:`changed` returns a new set."""

    def __init__(self, sources: Sequence, values: Mapping[str, Any]) -> None:
        self.sources = tuple(sources)
        self.values = dict(values)
        self._objects = {}
        for source in self.sources:
            cls, group = _split(source)
            try:
                self._objects[cls] = build(cls, self.values, group)
            except ValueError as err:      # the class's own validation (ConfigError & co)
                raise ConfigError(str(err).splitlines()[0]) from None

    def __getitem__(self, cls: type):
        return self._objects[cls]

    def changed(self, changes: Mapping[str, Any]) -> SettingsSet:
        """The set with some parameter values changed (ConfigError if a class refuses)."""
        return SettingsSet(self.sources, {**self.values, **changes})
