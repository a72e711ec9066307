"""Parameter metadata on settings dataclasses (ROS-free), like generate_parameter_library's
YAML: one declarative source for every node parameter.

A core's frozen settings dataclass marks a field as a node parameter with
``field(default=…, metadata=param('PI closed-loop bandwidth', unit='Hz', low=0.01,
high=200))``: description, SI unit ('' = unitless), inclusive range or choices, read-only
flag. :func:`specs` turns a settings class into :class:`ParamSpec` rows (name, type and
default from the field) and :func:`build` turns parameter values back into the settings
object; nodes/params.py declares the rows on an rclpy node. Defaults and ranges are
written once, on the field.
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from flexarm_nodes.errors import ConfigError

META_KEY = 'flexarm.param'
ARRAY_TYPES = {'float': 'double', 'int': 'integer', 'str': 'string', 'bool': 'bool'}


def param(description: str, unit: str | None = None, *, low: float | None = None,
          high: float | None = None, choices: Iterable[str] | None = None,
          read_only: bool = False, check: Callable[[Any], str | None] | None = None,
          name: str | None = None, uniform: bool = False, group: str = '') -> dict:
    """Field metadata declaring a node parameter.

    unit: SI unit of a number ('' = unitless; None only for str/bool parameters).
    low/high: inclusive range (of every entry of a list). choices: accepted strings.
    check: extra validation returning a reason, or None. name: the parameter name when it is
    not the field name. uniform: a per-joint tuple declared as one value for every joint.
    group: a tag for declaring part of a class (e.g. the estimator's model fields).
    """
    return {META_KEY: ParamSpec(name or '', None, description, unit, low, high,
                                None if choices is None else tuple(choices), read_only,
                                check, uniform=uniform, group=group)}


@dataclass(frozen=True)
class ParamSpec:
    """One node parameter.

    default: its type fixes the parameter type (float, int, bool, str, list of those).
    unit: SI unit shown in the description ('' = unitless, None = not stated).
    low/high: inclusive numeric range (None: unbounded on that side); for a list, of every
        entry.
    choices: accepted strings for a str parameter.
    check: extra validation, returns a reason string for a bad value, None if fine.
    read_only: cannot change after start.
    array_type: element type ('double', 'integer', 'string', 'bool') of a list parameter whose
        default is empty (rclpy cannot infer it from []); unset → value [].
    field: the settings field it sets ('' when not from a settings class).
    uniform: a per-joint tuple field declared as one value for every joint.
    group: a tag for declaring part of a settings class.
    """

    name: str
    default: Any
    description: str
    unit: str | None = None
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None
    read_only: bool = False
    check: Callable[[Any], str | None] | None = None
    array_type: str | None = None
    field: str = ''
    uniform: bool = False
    group: str = ''

    def range_text(self) -> str:
        if self.choices:
            return 'one of ' + ', '.join(self.choices)
        if self.low is None and self.high is None:
            return 'any'
        lo = '-inf' if self.low is None else f'{self.low:g}'
        hi = 'inf' if self.high is None else f'{self.high:g}'
        return f'[{lo}, {hi}]'

    @property
    def is_float(self) -> bool:
        """A float or float-list parameter (integers given for it are taken as floats)."""
        d = self.default
        return isinstance(d, float) or self.array_type == 'double' or (
            isinstance(d, list) and bool(d) and isinstance(d[0], float))

    def _out_of_range(self, x: float) -> bool:
        return (self.low is not None and x < self.low) or (self.high is not None and x > self.high)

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
        unit = f' {self.unit}' if self.unit else ''
        if isinstance(value, float) and not math.isfinite(value):
            return f'{self.name} = {value!r}: must be finite ({self.range_text()})'
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if self._out_of_range(value):
                return f'{self.name} = {value!r} out of range {self.range_text()}{unit}'
        if isinstance(value, (list, tuple)) and self.is_float:
            if not all(math.isfinite(float(v)) for v in value):
                return f'{self.name} = {list(value)!r}: entries must be finite'
            if any(self._out_of_range(float(v)) for v in value):
                return (f'{self.name} = {list(value)!r}: entries must be in '
                        f'{self.range_text()}{unit}')
        if self.choices is not None and value not in self.choices:
            return f'{self.name} = {value!r}: expected {self.range_text()}'
        if self.check is not None:
            why = self.check(value)
            if why:
                return f'{self.name} = {value!r}: {why}'
        return None


def _element(annotation: Any) -> str | None:
    """'float' for 'tuple[float, ...]' (the element type name of a tuple field), else None."""
    text = str(annotation).replace('typing.', '')
    if not text.startswith(('tuple[', 'Tuple[')):
        return None
    return text[text.index('[') + 1:].split(',')[0].split(']')[0].strip()


def _default(f: dataclasses.Field) -> Any:
    if f.default is not dataclasses.MISSING:
        return f.default
    if f.default_factory is not dataclasses.MISSING:
        return f.default_factory()
    raise ConfigError(f'settings field {f.name} has no default')


def declared_fields(cls: type, group: str | None = None) -> list[tuple[dataclasses.Field,
                                                                       ParamSpec]]:
    """The fields of settings class `cls` that are node parameters (optionally one group)."""
    out = []
    for f in dataclasses.fields(cls):
        meta = f.metadata.get(META_KEY)
        if meta is not None and (group is None or meta.group == group):
            out.append((f, meta))
    return out


def specs(cls: type, group: str | None = None) -> tuple[ParamSpec, ...]:
    """The parameter rows of settings class `cls`: name, type and default from each field,
    the rest from its :func:`param` metadata."""
    rows = []
    for f, m in declared_fields(cls, group):
        default = _default(f)
        element = _element(f.type)
        array_type = None
        if isinstance(default, tuple) and m.uniform:
            values = set(default)
            if len(values) != 1:
                raise ConfigError(f'{cls.__name__}.{f.name}: a uniform parameter needs equal '
                                  f'default entries, got {default}')
            default = float(default[0]) if element == 'float' else default[0]
        elif isinstance(default, tuple):
            default = [float(v) for v in default] if element == 'float' else list(default)
            array_type = ARRAY_TYPES.get(element or '')
        elif str(f.type) == 'float' and isinstance(default, int):
            default = float(default)
        rows.append(dataclasses.replace(m, name=m.name or f.name, default=default,
                                        array_type=array_type, field=f.name))
    return tuple(rows)


def build(cls: type, values: Mapping[str, Any], group: str | None = None, **extra):
    """An instance of settings class `cls` from parameter `values` (by parameter name; lists
    become tuples); fields that are not parameters keep their defaults unless in `extra`.
    The class's own validation errors propagate (ConfigError subclasses, ValueError)."""
    kw = dict(extra)
    for row in specs(cls, group):
        if row.name in values:
            v = values[row.name]
            kw[row.field] = tuple(v) if isinstance(v, list) else v
    return cls(**kw)


def settings_values(obj, group: str | None = None) -> dict[str, Any]:
    """{parameter name: value} of settings object `obj` (tuples as lists), the inverse of
    :func:`build`."""
    out = {}
    for row in specs(type(obj), group):
        v = getattr(obj, row.field)
        if isinstance(v, tuple):
            v = list(v)[0] if (isinstance(row.default, (float, int)) and v) else list(v)
        out[row.name] = v
    return out


def field_range(cls: type, name: str) -> tuple[float, float]:
    """(low, high) of field `name`'s parameter metadata (±inf where unbounded), for a core's
    own validation of the declared range."""
    meta = next(f.metadata[META_KEY] for f in dataclasses.fields(cls) if f.name == name)
    return (-math.inf if meta.low is None else meta.low,
            math.inf if meta.high is None else meta.high)


def check_ranges(obj, error: type[Exception] = ConfigError) -> None:
    """Validate every scalar number field of the settings dataclass `obj` against the range
    its parameter metadata declares (an int default asks for an integer), so a core's
    __post_init__ need not repeat the ranges; raises `error` with a one-line reason."""
    for f in dataclasses.fields(obj):
        meta = f.metadata.get(META_KEY)
        default = _default(f)
        if meta is None or (meta.low is None and meta.high is None) or \
                isinstance(default, bool) or not isinstance(default, (int, float)):
            continue
        v = getattr(obj, f.name)
        integer = isinstance(default, int)
        lo = -math.inf if meta.low is None else meta.low
        hi = math.inf if meta.high is None else meta.high
        if isinstance(v, bool) or not isinstance(v, (int, float)) or \
                (integer and not isinstance(v, int)) or not math.isfinite(v) or \
                not lo <= v <= hi:
            unit = f' {meta.unit}' if meta.unit else ''
            raise error(f'{f.name} = {v!r}: expected {"an integer" if integer else "a number"}'
                        f' in [{lo:g}, {hi:g}]{unit}')


# ---------------------------------------------------------------- named validators
def nonempty(value) -> str | None:
    """A list parameter that needs at least one entry (e.g. one per joint)."""
    return None if len(value) else 'expected at least one value (one per joint)'


def positive_entries(value) -> str | None:
    """Every entry > 0."""
    return None if all(v > 0 for v in value) else 'entries must be > 0'
