"""The YAML schema of `flexarm sweep SPEC.yaml`: one batch study, its grid or Monte-Carlo
draws and a base seed (docs/sweeps.md has the fields with their ranges and examples).

Top level: ``kind`` (ga_restarts, delay_map, model_error), ``seed`` (base seed, integer ≥ 0),
optional ``name`` and ``description``, then the kind's own fields. Every unknown field,
wrong type or value out of range is a :class:`SweepSpecError` of one line naming the file, the
field, the value and the accepted range.

Seeds: task i of a sweep with base seed s draws from ``numpy.random.default_rng(
SeedSequence([s, i]))`` (:func:`task_seed`, :func:`task_rng`), so a task's numbers depend on
(s, i) only — never on the executor, the worker or the order tasks finish in.
"""
from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.spec import Fields


class SweepSpecError(ConfigError):
    """A sweep specification is invalid; one line naming the field, value and range."""


class SweepKind(str, Enum):
    GA_RESTARTS = 'ga_restarts'
    DELAY_MAP = 'delay_map'
    MODEL_ERROR = 'model_error'


MOVES = ('quintic', 'ga')
LQR_COSTS = ('delay_free', 'predicted')


@dataclass(frozen=True)
class GaRestartsSpec:
    """The [OptPZT] GA on piezo_link from `restarts` seeds (task i: GA seed task_seed(s, i));
    population × generations per run; pzt: the L-type PZT feedback in the loop; settling:
    also simulate 12 s of the best move for its settling time to 1 µε."""

    restarts: int
    population: int = 50
    generations: int = 60
    pzt: bool = True
    settling: bool = True


@dataclass(frozen=True)
class DelayMapSpec:
    """The [DelayKF] §5.2–5.3 RMS-ratio map on fem_link: every (delay h [samples], Q0, R) of
    the grid, `duration` s of the two-tone excitation, RMS of the tip acceleration from
    `settle` s on, the hybrid law with or without the feed-forward, Q0·I on the delay-free
    state z (lqr_cost delay_free) or on the predicted state x(k+h) (predicted). The sensor
    noise is the same draw (seed s) at every point (common random numbers)."""

    delays: tuple[int, ...]
    q0: tuple[float, ...]
    r: tuple[float, ...]
    duration: float = 4.0
    settle: float = 0.5
    feedforward: bool = False
    lqr_cost: str = 'delay_free'


@dataclass(frozen=True)
class ModelErrorSpec:
    """Monte Carlo over the plant's error on piezo_link (offline/plant_mismatch.py): per draw
    a frequency factor uniform in [1 − x/100, 1 + x/100] (x = frequency_pct), a damping factor
    uniform in `damping` and a tip payload [kg] uniform in `payload`; each of `moves`
    (quintic; ga: the GA-optimised move for the nominal model, population × generations,
    seed s) is run on the mismatched plant with the nominal controller."""

    draws: int
    frequency_pct: float = 10.0
    damping: tuple[float, float] = (0.5, 2.0)
    payload: tuple[float, float] = (0.0, 0.0)
    moves: tuple[str, ...] = MOVES
    pzt: bool = True
    population: int = 50
    generations: int = 60
    settling: bool = True


KindSpec = GaRestartsSpec | DelayMapSpec | ModelErrorSpec


@dataclass(frozen=True)
class SweepSpec:
    kind: SweepKind
    seed: int
    name: str
    description: str
    study: KindSpec
    source: str = ''


def task_seed(base: int, index: int) -> int:
    """The integer seed of task `index` in a sweep with base seed `base` (module docstring)."""
    return int(np.random.SeedSequence([int(base), int(index)]).generate_state(1)[0])


def task_rng(base: int, index: int) -> np.random.Generator:
    """The random generator of task `index` (module docstring)."""
    return np.random.default_rng(np.random.SeedSequence([int(base), int(index)]))


_COMMON = ('kind', 'seed', 'name', 'description')
_FIELDS = {
    SweepKind.GA_RESTARTS: ('restarts', 'population', 'generations', 'pzt', 'settling'),
    SweepKind.DELAY_MAP: ('delays', 'q0', 'r', 'duration', 'settle', 'feedforward',
                          'lqr_cost'),
    SweepKind.MODEL_ERROR: ('draws', 'frequency_pct', 'damping', 'payload', 'moves', 'pzt',
                            'population', 'generations', 'settling'),
}
#: most tasks (grid points or draws) one sweep may hold
MAX_TASKS = 100000


def _flag(f: Fields, key: str, default: bool) -> bool:
    v = f.raw(key, default)
    if not isinstance(v, bool):
        raise SweepSpecError(f'{f.source}: {key} = {v!r}: expected true or false')
    return v


def _list(f: Fields, key: str, *, integer: bool, low: float, high: float,
          unit: str = '') -> tuple:
    v = f.raw(key)
    u = f' [{unit}]' if unit else ''
    if not isinstance(v, list) or not v:
        raise SweepSpecError(f'{f.source}: {key} = {v!r}: expected a non-empty list')
    out = []
    for i, x in enumerate(v):
        ok = not isinstance(x, bool) and (isinstance(x, int) if integer
                                          else isinstance(x, (int, float)))
        if not ok or not np.isfinite(x) or not low <= x <= high:
            what = 'an integer' if integer else 'a number'
            raise SweepSpecError(f'{f.source}: {key}[{i}] = {x!r}: expected {what} in '
                                 f'[{low:g}, {high:g}]{u}')
        out.append(int(x) if integer else float(x))
    if len(set(out)) != len(out):
        raise SweepSpecError(f'{f.source}: {key} = {v!r}: values must be distinct')
    return tuple(out)


def _range(f: Fields, key: str, default: tuple[float, float], low: float, high: float,
           unit: str = '') -> tuple[float, float]:
    v = f.raw(key, list(default))
    u = f' [{unit}]' if unit else ''
    ok = isinstance(v, list) and len(v) == 2 and all(
        isinstance(x, (int, float)) and not isinstance(x, bool) and np.isfinite(x) for x in v)
    if not ok or not low <= v[0] <= v[1] <= high:
        raise SweepSpecError(f'{f.source}: {key} = {v!r}: expected [low, high] with '
                             f'{low:g} <= low <= high <= {high:g}{u}')
    return float(v[0]), float(v[1])


def _ga_size(f: Fields) -> dict[str, int]:
    return {'population': f.integer('population', 50, low=4, high=10000),
            'generations': f.integer('generations', 60, low=0, high=10000)}


def _ga_restarts(f: Fields) -> GaRestartsSpec:
    return GaRestartsSpec(f.integer('restarts', low=1, high=MAX_TASKS), **_ga_size(f),
                          pzt=_flag(f, 'pzt', True), settling=_flag(f, 'settling', True))


def _delay_map(f: Fields) -> DelayMapSpec:
    spec = DelayMapSpec(
        _list(f, 'delays', integer=True, low=0, high=50, unit='samples'),
        _list(f, 'q0', integer=False, low=1e-6, high=1e15),
        _list(f, 'r', integer=False, low=1e-6, high=1e6),
        f.num('duration', 4.0, low=0.1, high=60.0, unit='s'),
        f.num('settle', 0.5, low=0.0, high=60.0, unit='s'),
        _flag(f, 'feedforward', False),
        f.text('lqr_cost', 'delay_free', choices=LQR_COSTS))
    if spec.settle >= spec.duration:
        raise SweepSpecError(f'{f.source}: settle = {spec.settle:g}: expected less than '
                             f'duration = {spec.duration:g} [s]')
    n = len(spec.delays) * len(spec.q0) * len(spec.r)
    if n > MAX_TASKS:
        raise SweepSpecError(f'{f.source}: delays × q0 × r = {n} points: expected at most '
                             f'{MAX_TASKS}')
    return spec


def _model_error(f: Fields) -> ModelErrorSpec:
    moves = f.raw('moves', list(MOVES))
    if not isinstance(moves, list) or not moves or any(m not in MOVES for m in moves) \
            or len(set(moves)) != len(moves):
        raise SweepSpecError(f'{f.source}: moves = {moves!r}: expected a list of distinct '
                             f'entries of {", ".join(MOVES)}')
    return ModelErrorSpec(
        f.integer('draws', low=1, high=MAX_TASKS),
        f.num('frequency_pct', 10.0, low=0.0, high=50.0, unit='%'),
        _range(f, 'damping', (0.5, 2.0), 0.0, 100.0),
        _range(f, 'payload', (0.0, 0.0), 0.0, 10.0, 'kg'),
        tuple(moves), _flag(f, 'pzt', True), **_ga_size(f),
        settling=_flag(f, 'settling', True))


_BUILD = {SweepKind.GA_RESTARTS: _ga_restarts, SweepKind.DELAY_MAP: _delay_map,
          SweepKind.MODEL_ERROR: _model_error}


def parse_sweep_spec(data: Any, source: str = 'sweep') -> SweepSpec:
    """A validated SweepSpec from a parsed YAML document. Raises SweepSpecError."""
    try:
        f = Fields(data, '', source)
        kinds = [k.value for k in SweepKind]
        kind = SweepKind(f.text('kind', choices=kinds))
        known = _COMMON + _FIELDS[kind]
        for key in f.data:
            if key not in known:
                raise SweepSpecError(f'{source}: {key}: unknown field for kind {kind.value}; '
                                     f'known: {", ".join(known)}')
        seed = f.integer('seed', 0, low=0, high=2**63 - 1)
        name = f.text('name', Path(source).stem)
        description = f.text('description', '')
        return SweepSpec(kind, seed, name, description, _BUILD[kind](f), source)
    except SweepSpecError:
        raise
    except ConfigError as err:
        raise SweepSpecError(str(err)) from None


def load_sweep_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep YAML. Raises SweepSpecError (one line)."""
    p = Path(path)
    try:
        data = yaml.safe_load(p.read_text())
    except OSError as err:
        raise SweepSpecError(f'{p}: {err.strerror or err}') from None
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' (line {mark.line + 1})' if mark is not None else ''
        raise SweepSpecError(f'{p.name}: not valid YAML{where}') from None
    return parse_sweep_spec(data, p.name)


def task_count(spec: SweepSpec) -> int:
    """How many tasks (restarts, grid points, draws) the sweep runs."""
    s = spec.study
    if isinstance(s, GaRestartsSpec):
        return s.restarts
    if isinstance(s, DelayMapSpec):
        return len(s.delays) * len(s.q0) * len(s.r)
    return s.draws
