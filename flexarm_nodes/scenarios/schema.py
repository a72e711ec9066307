"""The scenario file schema (version 1), parsed into frozen values with one-line errors.

```yaml
name: piezo_link_plant_only          # defaults to the file name
description: free text
robot: piezo_link                    # robot name or path; passed to every node as `robot`
namespace: /flexarm                  # optional, default /flexarm
duration: 5.0                        # wall seconds bringup runs (0 = until Ctrl-C)
start:                               # optional start configuration (plant_sim parameters)
  q: [0.0]                           #   -> initial_q [rad]
  elastic: []                        #   -> initial_elastic (model coordinates)
nodes:                               # processes, started in this order
  - node: plant_sim                  # module flexarm_nodes.nodes.<node>
    name: plant_sim                  # optional, unique process/log name (default: node)
    params: {clock_mode: realtime}   # ROS parameters (-p key:=value)
    remaps: {}                       # optional topic remaps
goals:                               # optional: goal configurations sent on `goal`
  - {at: 1.0, q: [1.5708]}           #   at = wall seconds after start
disturbances:                        # optional: wrench pulses sent on `disturbance`,
                                     #   force/torque in the link's frame, at its tip
  - {at: 2.0, link: link, force: [0, 1.0, 0], torque: [0, 0, 0]}
metrics: []                          # optional: names for `flexarm report` (free list)
```

Other engineers add their nodes as further `nodes` entries; nothing else changes.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.spec import Fields
from flexarm_nodes.paths import config_dir

NODE_NAME = re.compile(r'^[a-z][a-z0-9_]*$')


@dataclass(frozen=True)
class NodeEntry:
    node: str
    name: str
    params: dict[str, Any]
    remaps: dict[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class TimedGoal:
    at: float
    q: tuple[float, ...]


@dataclass(frozen=True)
class TimedDisturbance:
    at: float
    link: str
    force: tuple[float, float, float]
    torque: tuple[float, float, float]


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    robot: str
    namespace: str
    duration: float
    start_q: tuple[float, ...]
    start_elastic: tuple[float, ...]
    nodes: tuple[NodeEntry, ...]
    goals: tuple[TimedGoal, ...]
    disturbances: tuple[TimedDisturbance, ...]
    metrics: tuple[str, ...]
    path: Path

    def node_params(self, entry: NodeEntry) -> dict[str, Any]:
        """Parameters of one node: robot (unless set), start configuration for plant_sim,
        then the entry's own params."""
        params: dict[str, Any] = {'robot': self.robot}
        if entry.node == 'plant_sim':
            if self.start_q:
                params['initial_q'] = [float(x) for x in self.start_q]
            if self.start_elastic:
                params['initial_elastic'] = [float(x) for x in self.start_elastic]
        params.update(entry.params)
        return params


def scenario_file(name_or_path: str) -> Path:
    """An existing YAML path, or a shipped scenario's name (config/scenarios/<name>.yaml)."""
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        return p
    return config_dir() / 'scenarios' / f'{name_or_path}.yaml'


def shipped_scenarios() -> list[str]:
    return sorted(p.stem for p in (config_dir() / 'scenarios').glob('*.yaml'))


def scalar_ok(v: Any) -> bool:
    """A value `-p key:=value` can carry: finite number, bool, string, or a non-empty list of
    numbers, of bools or of strings."""
    if isinstance(v, float):
        return math.isfinite(v)
    if isinstance(v, (bool, int, str)):
        return True
    if isinstance(v, list) and v:
        if all(isinstance(x, str) for x in v) or all(isinstance(x, bool) for x in v):
            return True
        return all(isinstance(x, (int, float)) and not isinstance(x, bool)
                   and math.isfinite(x) for x in v)
    return False


def load_scenario(name_or_path: str) -> Scenario:
    """Parse and validate a scenario file. Raises ConfigError naming file and field."""
    path = scenario_file(name_or_path)
    if not path.is_file():
        raise ConfigError(f'scenario {name_or_path!r} not found ({path}); shipped: '
                          f'{", ".join(shipped_scenarios()) or "none"}')
    try:
        data = yaml.safe_load(path.read_text())
    except yaml.YAMLError as err:
        raise ConfigError(f'{path.name}: not valid YAML: {str(err).splitlines()[0]}') from None
    f = Fields(data, '', path.name)
    known = {'name', 'description', 'robot', 'namespace', 'duration', 'start', 'nodes',
             'goals', 'disturbances', 'metrics'}
    for key in f.data:
        if key not in known:
            raise f.fail(key, f.data[key], f'unknown field; known: {", ".join(sorted(known))}')
    robot = f.text('robot')
    namespace = f.text('namespace', '/flexarm')
    if not namespace.startswith('/'):
        raise f.fail('namespace', namespace, 'must start with /')
    start = f.sub('start', {})
    nodes = []
    for e in f.items('nodes'):
        node = e.text('node')
        if not NODE_NAME.match(node):
            raise e.fail('node', node, 'expected a node module name like plant_sim')
        params = e.sub('params', {})
        for key, value in params.data.items():
            if not isinstance(key, str) or not scalar_ok(value):
                raise params.fail(str(key), value, 'expected a finite number, bool, string or '
                                  'a non-empty list of one of those')
        remaps = e.sub('remaps', {})
        nodes.append(NodeEntry(node, e.text('name', node), dict(params.data),
                               {str(k): str(v) for k, v in remaps.data.items()}))
    if not nodes:
        raise f.fail('nodes', [], 'at least one node entry is needed')
    names = [n.name for n in nodes]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise f.fail('nodes', dup, 'process names must be unique (set `name:`)')
    goals = tuple(TimedGoal(g.num('at', low=0.0, unit='s'), tuple(g.vector('q', unit='rad')))
                  for g in f.items('goals', []))
    dists = tuple(TimedDisturbance(d.num('at', low=0.0, unit='s'), d.text('link'),
                                   tuple(d.vector('force', 3, [0.0] * 3, unit='N')),
                                   tuple(d.vector('torque', 3, [0.0] * 3, unit='N·m')))
                  for d in f.items('disturbances', []))
    metrics = f.raw('metrics', [])
    if not isinstance(metrics, list) or not all(isinstance(m, str) for m in metrics):
        raise f.fail('metrics', metrics, 'expected a list of names')
    return Scenario(
        name=f.text('name', path.stem), description=f.text('description', ''), robot=robot,
        namespace=namespace, duration=f.num('duration', low=0.0, unit='s'),
        start_q=tuple(start.vector('q', None, [], unit='rad')),
        start_elastic=tuple(start.vector('elastic', None, [])), nodes=tuple(nodes),
        goals=goals, disturbances=dists, metrics=tuple(metrics), path=path)
