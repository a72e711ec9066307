"""Scenario-level parameter overrides: ``NODE.KEY=VALUE`` (e.g. ``mpc_planner.beta=0``).

`flexarm bringup SCENARIO --param mpc_planner.beta=0` runs a shipped scenario with one node
parameter changed ([EAMPC]: β = 0 is the conventional planner) without copying the file.
VALUE is read as YAML (``0``, ``true``, ``[1, 2]``, ``abc``) and must be a value the schema
accepts for node parameters; an integer replacing a float of the file becomes a float (ROS
refuses an INTEGER for a DOUBLE parameter), otherwise write ``0.0`` for a double.
"""
from __future__ import annotations

import dataclasses
import re

import yaml

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.scenarios.schema import Scenario, scalar_ok

_OVERRIDE = re.compile(r'^([a-z][a-z0-9_]*)\.([A-Za-z_][A-Za-z0-9_.]*)=(.*)$')


def parse_override(text: str) -> tuple[str, str, object]:
    """(process name, parameter, value) of ``NODE.KEY=VALUE``; ConfigError names the text."""
    m = _OVERRIDE.match(text.strip())
    if not m:
        raise ConfigError(f'--param {text!r}: expected NODE.KEY=VALUE, e.g. mpc_planner.beta=0')
    name, key, raw = m.groups()
    try:
        value = yaml.safe_load(raw) if raw.strip() else ''
    except yaml.YAMLError:
        value = raw
    if not scalar_ok(value):
        raise ConfigError(f'--param {text!r}: value {raw!r}: expected a finite number, bool, '
                          'string or a non-empty list of one of those')
    return name, key, value


def apply_overrides(sc: Scenario, overrides: list[str]) -> Scenario:
    """A copy of `sc` with each ``NODE.KEY=VALUE`` applied to the process named NODE."""
    if not overrides:
        return sc
    nodes = {e.name: e for e in sc.nodes}
    order = [e.name for e in sc.nodes]
    for text in overrides:
        name, key, value = parse_override(text)
        if name not in nodes:
            raise ConfigError(f'--param {text!r}: no process {name!r} in scenario {sc.name}; '
                              f'processes: {", ".join(order)}')
        entry = nodes[name]
        old = entry.params.get(key)
        if isinstance(old, float) and isinstance(value, int) and not isinstance(value, bool):
            value = float(value)  # beta=0 for a double parameter the file writes as 1.5
        nodes[name] = dataclasses.replace(entry, params={**entry.params, key: value})
    return dataclasses.replace(sc, nodes=tuple(nodes[n] for n in order))
