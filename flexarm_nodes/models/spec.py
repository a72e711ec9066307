"""Reading robot YAML files: typed field access whose errors name the field and the range.

A robot file is data (docs/architecture.md, Robots; schemas in docs/tudora.md, docs/linear.md).
Model builders read their sections through :class:`Fields`, so a malformed file gives one line
such as
``tudora3.yaml: links[1].elastic.modulus = -7e10: must be > 0 [Pa]``.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import yaml

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.paths import robot_file

_MISSING = object()


class Fields:
    """A YAML mapping with a path, for validated access."""

    def __init__(self, data: Any, path: str, source: str) -> None:
        if not isinstance(data, dict):
            raise ConfigError(f'{source}: {path or "top level"} must be a mapping, '
                              f'got {type(data).__name__}')
        self.data, self.path, self.source = data, path, source

    def _where(self, key: str) -> str:
        return f'{self.path}.{key}' if self.path else key

    def fail(self, key: str, value: Any, why: str) -> ConfigError:
        return ConfigError(f'{self.source}: {self._where(key)} = {value!r}: {why}')

    def has(self, key: str) -> bool:
        return key in self.data

    def raw(self, key: str, default: Any = _MISSING) -> Any:
        if key not in self.data:
            if default is _MISSING:
                raise ConfigError(f'{self.source}: missing field {self._where(key)}')
            return default
        return self.data[key]

    def num(self, key: str, default: Any = _MISSING, *, low: float | None = None,
            high: float | None = None, low_open: bool = False, unit: str = '') -> float:
        """A finite number in [low, high] (or (low, high] with low_open)."""
        v = self.raw(key, default)
        u = f' [{unit}]' if unit else ''
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            raise self.fail(key, v, f'expected a number{u}')
        v = float(v)
        if not math.isfinite(v):
            raise self.fail(key, v, f'must be finite{u}')
        if low is not None and (v <= low if low_open else v < low):
            raise self.fail(key, v, f'must be {">" if low_open else ">="} {low:g}{u}')
        if high is not None and v > high:
            raise self.fail(key, v, f'must be <= {high:g}{u}')
        return v

    def integer(self, key: str, default: Any = _MISSING, *, low: int | None = None,
                high: int | None = None) -> int:
        v = self.raw(key, default)
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.fail(key, v, 'expected an integer')
        if (low is not None and v < low) or (high is not None and v > high):
            raise self.fail(key, v, f'must be in [{low}, {high}]')
        return v

    def text(self, key: str, default: Any = _MISSING, *,
             choices: Sequence[str] | None = None) -> str:
        v = self.raw(key, default)
        if not isinstance(v, str):
            raise self.fail(key, v, 'expected a string')
        if choices is not None and v not in choices:
            raise self.fail(key, v, f'expected one of {", ".join(choices)}')
        return v

    def vector(self, key: str, n: int | None = None, default: Any = _MISSING,
               unit: str = '') -> list[float]:
        v = self.raw(key, default)
        if not isinstance(v, (list, tuple)) or not all(
                isinstance(x, (int, float)) and not isinstance(x, bool) for x in v):
            raise self.fail(key, v, 'expected a list of numbers')
        if n is not None and len(v) != n:
            raise self.fail(key, v, f'expected {n} numbers')
        if not all(math.isfinite(float(x)) for x in v):
            raise self.fail(key, v, 'must be finite')
        return [float(x) for x in v]

    def sub(self, key: str, default: Any = _MISSING) -> Fields:
        return Fields(self.raw(key, default), self._where(key), self.source)

    def items(self, key: str, default: Any = _MISSING) -> list[Fields]:
        v = self.raw(key, default)
        if not isinstance(v, list):
            raise self.fail(key, v, 'expected a list')
        return [Fields(x, f'{self._where(key)}[{i}]', self.source) for i, x in enumerate(v)]


def load_robot_fields(name_or_path: str) -> tuple[Fields, Path]:
    """Parse a robot YAML (by shipped name or path) into Fields; errors are ConfigError."""
    path = robot_file(name_or_path)
    if not path.is_file():
        from flexarm_nodes.paths import shipped_robots

        raise ConfigError(f'robot {name_or_path!r} not found ({path}); shipped robots: '
                          f'{", ".join(shipped_robots())}')
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f'{path.name}: not valid YAML: {str(err).splitlines()[0]}') from None
    return Fields(data, '', path.name), path
