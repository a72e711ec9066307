"""The sweep tasks: built from a spec the same way every time, each one deterministic from
its own fields (a task run twice, or after other tasks, gives the same row), the delay-map
point equal to the [DelayKF] study it reuses, model-error draws inside their ranges."""
from __future__ import annotations

import math
import pickle

import numpy as np
import pytest

from flexarm_nodes.offline.sweep_spec import parse_sweep_spec, task_seed
from flexarm_nodes.offline.sweep_table import same_tables
from flexarm_studies.paper_runs import fem_rms_ratios
from flexarm_studies.sweep_summary import summary_lines
from flexarm_studies.sweep_tasks import (
    DelayPointTask,
    ModelErrorTask,
    build_tasks,
    run_task,
)

GA = {'kind': 'ga_restarts', 'seed': 0, 'restarts': 2, 'population': 12, 'generations': 4,
      'settling': False}
DELAY = {'kind': 'delay_map', 'delays': [0, 2], 'q0': [1e8], 'r': [1.0, 10.0],
         'duration': 1.0}
ERROR = {'kind': 'model_error', 'seed': 1, 'draws': 4, 'frequency_pct': 20,
         'damping': [0.5, 1.5], 'payload': [0.0, 0.01], 'moves': ['quintic', 'ga']}


def test_tasks_are_built_identically_and_pickle():
    spec = parse_sweep_spec(GA)
    tasks = build_tasks(spec)
    assert tasks == build_tasks(spec)
    assert [t.seed for t in tasks] == [task_seed(0, 0), task_seed(0, 1)]
    assert pickle.loads(pickle.dumps(tasks)) == tasks
    grid = build_tasks(parse_sweep_spec(DELAY))
    assert [(t.delay, t.r) for t in grid] == [(0, 1.0), (2, 1.0), (0, 10.0), (2, 10.0)]
    assert [t.index for t in grid] == [0, 1, 2, 3]


def test_model_error_draws_lie_in_their_ranges_and_need_the_ga_move():
    spec = parse_sweep_spec(ERROR)
    with pytest.raises(ValueError, match="pass ga_move"):
        build_tasks(spec)
    ga = tuple(0.01 * k for k in range(10))
    tasks = build_tasks(spec, ga)
    assert tasks == build_tasks(spec, ga)
    for t in tasks:
        assert 0.8 <= t.frequency_factor <= 1.2 and 0.5 <= t.damping_factor <= 1.5
        assert 0.0 <= t.payload <= 0.01
        assert t.deviations == ((0.0,) * 10, ga)
    assert len({t.frequency_factor for t in tasks}) == 4


def test_ga_restart_rows_are_deterministic_and_differ_by_seed():
    a, b = build_tasks(parse_sweep_spec(GA))
    ra = run_task(a)
    rb = run_task(b)
    assert same_tables([run_task(a)], [ra])             # again, after another task
    assert ra['seed'] == a.seed and ra['restart'] == 0 and math.isnan(ra['settling_s'])
    assert ra['evaluations'] == 12 + 4 * (12 - 2)        # elites are not re-evaluated
    assert ra['fitness_ratio'] == ra['best_fitness'] / ra['quintic_fitness'] <= 1.0
    assert [ra[f'delta_{k}'] for k in range(10)] != [rb[f'delta_{k}'] for k in range(10)]
    assert list(ra) == list(rb)


def test_a_delay_point_is_the_delaykf_study_at_that_point():
    from threadpoolctl import threadpool_limits

    row = run_task(DelayPointTask(0, 0, 2, 1e8, 1.0, 1.0, 0.5, False))
    with threadpool_limits(limits=1):         # as run_task runs it (same bits)
        study = fem_rms_ratios(delays=(2,), duration=1.0, q0=1e8, r=1.0)
    assert row['rms_ratio'] == study.ratios[(2, False)]
    assert row['peak_voltage'] == study.peak_voltage[(2, False)]
    other_noise = run_task(DelayPointTask(0, 1, 2, 1e8, 1.0, 1.0, 0.5, False))
    assert other_noise['rms_ratio'] != row['rms_ratio']
    predicted = run_task(DelayPointTask(0, 0, 2, 1e8, 1.0, 1.0, 0.5, False, 'predicted'))
    assert predicted['lqr_cost'] == 'predicted' and predicted['rms_ratio'] != row['rms_ratio']


def test_model_error_row_nominal_plant_matches_the_move_problem():
    """With no mismatch the quintic's energies are the GA fitness problem's own."""
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.offline.batch_sim import LoopSpec
    from flexarm_nodes.offline.ga_move import MoveProblem

    t = ModelErrorTask(0, 0, 1.0, 1.0, 0.0, ('quintic',), ((0.0,) * 10,), True, False)
    row = run_task(t)
    parts = MoveProblem(build_plant('piezo_link'), loop=LoopSpec(pzt=True)).parts(
        np.zeros((1, 10)))
    assert row['quintic_move_energy'] == pytest.approx(parts.move[0], rel=1e-12)
    assert row['quintic_residual_energy'] == pytest.approx(parts.residual[0], rel=1e-12)
    assert row['first_frequency_hz'] == pytest.approx(3.8936, abs=1e-4)


def test_a_softer_plant_rings_longer_after_the_quintic():
    base = dict(index=0, seed=0, damping_factor=1.0, payload=0.0, moves=('quintic',),
                deviations=((0.0,) * 10,), pzt=False, settling=True)
    nominal = run_task(ModelErrorTask(frequency_factor=1.0, **base))
    light_damping = run_task(ModelErrorTask(frequency_factor=1.0, **{**base,
                                                                     'damping_factor': 0.5}))
    assert light_damping['quintic_settling_s'] > nominal['quintic_settling_s']
    assert light_damping['quintic_residual_energy'] > nominal['quintic_residual_energy']


def test_summaries_name_the_best_point():
    rows = [{'point': i, 'seed': 0, 'delay': h, 'q0': 1e8, 'r': 1.0, 'feedforward': False,
             'rms_ratio': v, 'peak_voltage': 10.0} for i, (h, v) in enumerate(
                 [(0, 0.1), (3, 0.04), (6, 0.05)])]
    from flexarm_nodes.offline.sweep_spec import SweepKind

    lines = summary_lines(SweepKind.DELAY_MAP, rows)
    assert lines[0].startswith('3 points: lowest RMS ratio 0.0400 at h = 3, Q0 = 1e+08, R = 1')
    assert lines[1] == 'lowest RMS ratio per delay: h=0: 0.1000, h=3: 0.0400, h=6: 0.0500'


def test_a_row_does_not_depend_on_the_callers_blas_threads():
    """Draw 2 of config/sweeps/model_error.yaml (with a fixed move) differed in the last bits
    between one and two OpenBLAS threads on this project's machines (run_model_error called
    directly); run_task runs every task with one, whatever the caller set."""
    from threadpoolctl import threadpool_limits

    from flexarm_nodes.offline.sweep_spec import load_sweep_spec
    from flexarm_nodes.paths import config_dir
    from flexarm_studies.sweep_tasks import run_model_error

    spec = load_sweep_spec(config_dir() / 'sweeps' / 'model_error.yaml')
    task = build_tasks(spec, tuple(0.05 * math.sin(k) for k in range(10)))[2]
    with threadpool_limits(limits=2):
        two = run_task(task)
    with threadpool_limits(limits=1):
        one = run_model_error(task)
    assert same_tables([two], [one])
