"""Scenario parameter overrides and the [EAMPC] goal-run figures (ROS-free)."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py.values import Level, StatusEntry
from flexarm_nodes.cli.bag_series import RunData
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.metrics.series import Series
from flexarm_nodes.planning.reference import EXPERIMENTS
from flexarm_nodes.scenarios.comparison import comparison_lines, goal_run_figures
from flexarm_nodes.scenarios.overrides import apply_overrides, parse_override
from flexarm_nodes.scenarios.schema import load_scenario


@pytest.mark.parametrize('number', [1, 2, 3, 4])
def test_shipped_table2_scenarios_match_the_paper(number):
    start, goal = EXPERIMENTS[number]
    for name, beta in ((f'tudora_exp{number}', 1.5), (f'tudora_exp{number}_conventional', 0.0)):
        sc = load_scenario(name)
        np.testing.assert_allclose(sc.start_q, start, atol=1e-6)
        np.testing.assert_allclose(sc.goals[0].q, goal, atol=1e-6)
        by = {e.name: sc.node_params(e) for e in sc.nodes}
        assert by['mpc_planner']['beta'] == beta and by['mpc_planner']['lockstep'] is True
        assert by['plant_sim']['clock_mode'] == 'lockstep'
        assert by['vibration_damping']['strain_gains'] == [0.0022, 0, 0, 0, 0, -0.0075]
        assert by['velocity_controller']['wait_for_damping'] is True
        assert len(sc.start_elastic) == (10 if number == 3 else 0)


def test_experiment3_start_hits_plane1_by_50_microstrain():
    from flexarm_nodes.models.registry import build_plant

    sc = load_scenario('tudora_exp3')
    plant = build_plant('tudora3', 0)
    plant.reset(sc.start_q)
    rest = np.array(plant.strain())
    plant.set_elastic_state(sc.start_elastic)
    hit = np.array(plant.strain()) - rest
    assert 45.0 < hit[0] < 55.0 and abs(hit[1]) < 1.0


def test_override_sets_one_parameter_and_keeps_the_type():
    sc = apply_overrides(load_scenario('tudora_exp3'), ['mpc_planner.beta=0',
                                                        'plant_sim.marker_rate=10.0'])
    by = {e.name: e.params for e in sc.nodes}
    assert by['mpc_planner']['beta'] == 0.0 and isinstance(by['mpc_planner']['beta'], float)
    assert by['plant_sim']['marker_rate'] == 10.0 and by['plant_sim']['clock_mode'] == 'lockstep'
    assert parse_override('velocity_controller.kp=[1, 2, 3]')[2] == [1, 2, 3]


@pytest.mark.parametrize('text, words', [
    ('beta=0', 'expected NODE.KEY=VALUE'),
    ('planner.beta=0', "no process 'planner'"),
    ('mpc_planner.beta=[]', 'expected a finite number'),
])
def test_bad_override_is_one_line(text, words):
    with pytest.raises(ConfigError) as err:
        apply_overrides(load_scenario('tudora_exp3'), [text])
    assert words in str(err.value) and '\n' not in str(err.value)


def _run(decay: float, f11: float) -> RunData:
    """Synthetic run: hit at t = 0, gauge1 = 3 + 50 e^{-decay t}; goal accepted at 1 s, reached
    at 4 s."""
    t = np.arange(0.0, 8.0, 0.01)
    x = 50.0 * np.exp(-decay * t) + 3.0
    strain = Series.from_rows(list(t), [[a, 0.0] for a in x], ('gauge1', 'gauge2'))
    joints = Series.from_rows([0.0, 8.0], [[0, -1.57, 0], [0, -0.5, 0]],
                              ('joint1.position', 'joint2.position', 'joint3.position'))

    def st(**v):
        return [StatusEntry('mpc_planner', Level.OK, '', 'tudora3', {k: str(x) for k, x in
                                                                    v.items()})]
    status = [(0.5, st(state='idle', goal_id='', f11='0.0')),
              (1.0, st(event='accepted', goal_id='g')),
              (2.0, st(state='moving', goal_id='g', f11=f11)),
              (4.0, st(state='reached', goal_id='g', f11='0.1'))]
    return RunData(joints=joints, strain=strain, status=status)


def test_goal_run_figures_against_closed_forms():
    f = goal_run_figures(_run(2.0, 0.8), 'gauge1', 5.0)
    assert f.time_to_reach_s == pytest.approx(3.0) and f.goal_at_s == pytest.approx(1.0)
    assert f.f11_peak == pytest.approx(0.8)
    assert f.q2_range == (-1.57, -0.5)
    # 50 e^{-2 τ} < 5 for τ > ln(10)/2; offset = 3 (mean of the last 10 %, decayed)
    assert f.settling_s == pytest.approx(np.log(10) / 2, abs=0.011)
    # RMS of 50 e^{-2t} over 8 s ≈ sqrt(50² / (4 · 8))
    assert f.rms == pytest.approx(np.sqrt(2500 / 32), rel=0.02)
    slow = goal_run_figures(_run(1.0, 0.0), 'gauge1', 5.0)
    lines = comparison_lines(slow, f, 5.0)
    assert 'RMS ratio 0.7' in lines[-1] and 'settling-time ratio 0.5' in lines[-1]


def _motion_run(accepted: float, hit: float) -> RunData:
    """gauge1 = motion-induced strain 10 sin(t − t_acc) after the goal + hit·e^{−2t}."""
    t = np.arange(0.0, 6.0, 0.002)
    x = np.where(t >= accepted, 10 * np.sin(t - accepted), 0.0) + hit * np.exp(-2 * t)
    strain = Series.from_rows(list(t), [[a, 0.0] for a in x], ('gauge1', 'gauge2'))
    st = [StatusEntry('mpc_planner', Level.OK, '', 'tudora3', {'event': 'accepted',
                                                               'goal_id': 'g'})]
    return RunData(strain=strain, status=[(accepted, st)])


def test_disturbance_response_removes_the_motion_induced_strain():
    from flexarm_nodes.scenarios.comparison import disturbance_response, response_figures

    t, d = disturbance_response(_motion_run(0.2, 50.0), _motion_run(0.05, 0.0))
    assert t[0] == pytest.approx(0.15, abs=0.003)  # the quiet run starts 0.15 s earlier
    np.testing.assert_allclose(d, 50.0 * np.exp(-2 * t), atol=1e-6)
    r = response_figures(t, d, 5.0)
    assert r.settling_s == pytest.approx(np.log(10) / 2 - 0.15, abs=0.003)
    assert r.peak == pytest.approx(50 * np.exp(-2 * t[0]), rel=1e-6)


def _ringing_run(accepted: float, hit: float, sigma: float) -> RunData:
    """gauge1 = motion-induced 10 sin(t − t_acc) after the goal + hit·e^{−σt} sin(2π·4 t)."""
    t = np.arange(0.0, 6.0, 0.002)
    x = np.where(t >= accepted, 10 * np.sin(t - accepted), 0.0) + \
        hit * np.exp(-sigma * t) * np.sin(8 * np.pi * t)
    strain = Series.from_rows(list(t), [[a, 0.0] for a in x], ('gauge1', 'gauge2'))
    st = [StatusEntry('mpc_planner', Level.OK, '', 'tudora3', {'event': 'accepted',
                                                               'goal_id': 'g'})]
    return RunData(strain=strain, status=[(accepted, st)])


def test_isolated_plane1_decay_of_two_planners_and_the_demo_lines():
    from flexarm_nodes.scenarios.comparison import decay_lines, isolated_plane1_decay

    decays = {k: isolated_plane1_decay(_ringing_run(0.0, 50.0, sigma),
                                       _ringing_run(0.0, 0.0, sigma), window=0.25)
              for k, sigma in (('conventional', 2.0), ('aware', 4.0))}
    for k, sigma in (('conventional', 2.0), ('aware', 4.0)):
        # first peak at a quarter period (1/16 s), then ln(10)/σ, last crossing ≤ T/2 earlier
        expected = 1 / 16 + np.log(10) / sigma
        assert expected - 0.125 <= decays[k].decay_time_s <= expected + 0.002
        assert decays[k].decay_rate == pytest.approx(sigma, rel=0.15)
    lines = decay_lines(decays, {'conventional': 'conventional (β=0)', 'aware': 'aware (model)'})
    ratio = decays['aware'].decay_time_s / decays['conventional'].decay_time_s
    assert lines[-2].startswith('  aware (model) / conventional: plane-1 decay-time ratio '
                                f'{ratio:.2f}, decay-rate ratio 2.0')
    assert 'decay time T10' in lines[3] and ratio < 0.7


def test_the_isolated_decay_counts_the_hit_from_its_start_when_the_quiet_goal_came_earlier():
    from flexarm_nodes.scenarios.comparison import disturbance_response, isolated_plane1_decay

    hit, quiet = _ringing_run(0.2, 50.0, 2.0), _ringing_run(0.05, 0.0, 2.0)
    t, d = disturbance_response(hit, quiet, from_hit=True)
    assert t[0] == 0.0
    np.testing.assert_allclose(d, 50.0 * np.exp(-2 * t) * np.sin(8 * np.pi * t), atol=1e-6)
    r = isolated_plane1_decay(hit, quiet, window=0.25)
    assert r.peak == pytest.approx(50.0 * np.exp(-2 / 16), rel=0.01)   # the first peak kept
