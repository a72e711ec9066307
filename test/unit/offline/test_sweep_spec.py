"""The `flexarm sweep` spec: every shipped example loads; a bad field is one line naming the
field, the value and the accepted range; task seeds depend on (base seed, index) only."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.offline.sweep_spec import (
    DelayMapSpec,
    GaRestartsSpec,
    ModelErrorSpec,
    SweepKind,
    SweepSpecError,
    load_sweep_spec,
    parse_sweep_spec,
    task_count,
    task_rng,
    task_seed,
)
from flexarm_nodes.paths import config_dir

SHIPPED = sorted((config_dir() / 'sweeps').glob('*.yaml'))


def test_the_examples_are_shipped_small_and_large():
    names = {p.stem for p in SHIPPED}
    for kind in SweepKind:
        assert {kind.value, f'{kind.value}_small'} <= names


@pytest.mark.parametrize('path', SHIPPED, ids=lambda p: p.stem)
def test_every_shipped_spec_loads(path):
    spec = load_sweep_spec(path)
    assert spec.name == path.stem and spec.source == path.name
    assert spec.kind.value in path.stem
    assert task_count(spec) >= 1


def test_defaults_and_grid_size():
    spec = parse_sweep_spec({'kind': 'delay_map', 'delays': [0, 3], 'q0': [1e8, 1e6],
                             'r': [1, 10, 30]}, 'm.yaml')
    assert spec.kind is SweepKind.DELAY_MAP and spec.seed == 0 and spec.name == 'm'
    assert spec.study == DelayMapSpec((0, 3), (1e8, 1e6), (1.0, 10.0, 30.0), 4.0, 0.5, False,
                                      'delay_free')
    assert task_count(spec) == 12
    ga = parse_sweep_spec({'kind': 'ga_restarts', 'restarts': 3, 'seed': 7}).study
    assert ga == GaRestartsSpec(3, 50, 60, True, True)
    me = parse_sweep_spec({'kind': 'model_error', 'draws': 5, 'moves': ['quintic']}).study
    assert me == ModelErrorSpec(5, 10.0, (0.5, 2.0), (0.0, 0.0), ('quintic',), True, 50, 60,
                                True)


@pytest.mark.parametrize('doc, message', [
    ({}, 's.yaml: missing field kind'),
    ({'kind': 'grid'}, "kind = 'grid': expected one of ga_restarts, delay_map, model_error"),
    ({'kind': 'ga_restarts', 'restarts': 2, 'populaton': 9},
     's.yaml: populaton: unknown field for kind ga_restarts; known: kind, seed, name, '
     'description, restarts, population, generations, pzt, settling'),
    ({'kind': 'ga_restarts', 'restarts': 0}, 'restarts = 0: must be in [1, 100000]'),
    ({'kind': 'ga_restarts', 'restarts': 2, 'population': 2},
     'population = 2: must be in [4, 10000]'),
    ({'kind': 'ga_restarts', 'restarts': 2, 'seed': -1}, 'seed = -1: must be in [0, '),
    ({'kind': 'ga_restarts', 'restarts': 2, 'pzt': 'yes'}, "pzt = 'yes': expected true or false"),
    ({'kind': 'delay_map', 'delays': [0, 1.5], 'q0': [1e8], 'r': [1]},
     'delays[1] = 1.5: expected an integer in [0, 50] [samples]'),
    ({'kind': 'delay_map', 'delays': [0, 0], 'q0': [1e8], 'r': [1]},
     'delays = [0, 0]: values must be distinct'),
    ({'kind': 'delay_map', 'delays': [], 'q0': [1e8], 'r': [1]},
     'delays = []: expected a non-empty list'),
    ({'kind': 'delay_map', 'delays': [0], 'q0': [1e8], 'r': [0]},
     'r[0] = 0: expected a number in [1e-06, 1e+06]'),
    ({'kind': 'delay_map', 'delays': [0], 'q0': [1e8], 'r': [1], 'duration': 0.5,
      'settle': 0.5}, 'settle = 0.5: expected less than duration = 0.5 [s]'),
    ({'kind': 'delay_map', 'delays': [0], 'q0': [1e8], 'r': [1], 'duration': 100},
     'duration = 100.0: must be <= 60 [s]'),
    ({'kind': 'delay_map', 'delays': [0], 'q0': [1e8], 'r': [1], 'lqr_cost': 'z'},
     "lqr_cost = 'z': expected one of delay_free, predicted"),
    ({'kind': 'model_error', 'draws': 3, 'frequency_pct': 60},
     'frequency_pct = 60.0: must be <= 50 [%]'),
    ({'kind': 'model_error', 'draws': 3, 'damping': [2.0, 0.5]},
     'damping = [2.0, 0.5]: expected [low, high] with 0 <= low <= high <= 100'),
    ({'kind': 'model_error', 'draws': 3, 'payload': [0.0]},
     'payload = [0.0]: expected [low, high] with 0 <= low <= high <= 10 [kg]'),
    ({'kind': 'model_error', 'draws': 3, 'moves': ['quintic', 'zv']},
     "moves = ['quintic', 'zv']: expected a list of distinct entries of quintic, ga"),
    ([1, 2], 's.yaml: top level must be a mapping, got list'),
])
def test_a_bad_field_is_one_line_naming_value_and_range(doc, message):
    with pytest.raises(SweepSpecError) as err:
        parse_sweep_spec(doc, 's.yaml')
    text = str(err.value)
    assert message in text and '\n' not in text
    assert text.startswith('s.yaml')


def test_unreadable_files_are_one_line(tmp_path):
    with pytest.raises(SweepSpecError, match=r'nope\.yaml: No such file'):
        load_sweep_spec(tmp_path / 'nope.yaml')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('kind: [ga_restarts\n')
    with pytest.raises(SweepSpecError, match=r'^bad\.yaml: not valid YAML \(line \d+\)$'):
        load_sweep_spec(bad)


def test_task_seeds_depend_on_base_and_index_only():
    assert task_seed(0, 3) == task_seed(0, 3)
    seeds = {task_seed(b, i) for b in range(3) for i in range(50)}
    assert len(seeds) == 150
    a = task_rng(5, 2).random(4)
    np.random.seed(123)                       # the global state plays no part
    b = task_rng(5, 2).random(4)
    assert np.array_equal(a, b)
    assert not np.array_equal(a, task_rng(5, 3).random(4))
