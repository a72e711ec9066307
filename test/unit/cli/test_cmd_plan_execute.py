"""`flexarm plan` end to end (files written and read back) and the checks `flexarm execute`
makes before it talks to DDS: bad input exits 2 with one line, nothing is written or sent."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.cli.cmd_execute import settle_threshold
from flexarm_nodes.cli.execute_client import stop_point
from flexarm_nodes.cli.main import main
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.trajectory_file import controller_limits, load


def one_line_error(capsys, prog: str) -> str:
    err = capsys.readouterr().err.strip()
    assert err.startswith(f'flexarm {prog}: ') and '\n' not in err and 'Traceback' not in err
    return err


def test_plan_quintic_writes_a_loadable_file(tmp_path, capsys):
    out = tmp_path / 'q.yaml'
    assert main(['plan', 'quintic', '--robot', 'piezo_link', '--from', '0', '--to', '90',
                 '--deg', '--duration', '0.5', '--out', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'quintic move for piezo_link: 51 points, 0.500 s' in text
    assert 'hub: 0.0000 -> 1.5708 rad, peak |v| 5.890 rad/s (limit 10.5), peak |a| 36.23' \
        in text
    assert f'written: {out}' in text
    p = load(out)
    assert p.method == 'quintic' and p.goal[0] == pytest.approx(np.pi / 2)


def test_plan_shaped_prints_the_shaper(tmp_path, capsys):
    out = tmp_path / 's.yaml'
    assert main(['plan', 'shaped', '--robot', 'piezo_link', '--from', '0', '--to', '1',
                 '--duration', '0.5', '--shaper', 'zv', '--out', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'shaper ZV*ZV*ZV: 8 impulses, +' in text and '3.894 Hz ζ=0.0230' in text
    assert load(out).shaper.kind == 'ZV*ZV*ZV'


@pytest.mark.parametrize('argv,message', [
    (['quintic', '--robot', 'piezo_link', '--from', '0', '--to', '1.5708', '--duration',
      '0.2'], 'flexarm plan: --duration 0.2 s is too short: joint hub would reach '
     'acceleration 226.7 rad/s² (limit 80 rad/s²); the shortest duration that works is '
     '0.337 s'),
    (['quintic', '--robot', 'tudora3', '--from', '0', '0', '--to', '1', '1', '1',
      '--duration', '5'], 'flexarm plan: --from: 2 values, expected 3 for tudora3'),
    (['ga', '--robot', 'tudora3', '--from', '0', '0', '0', '--to', '0', '0', '0.3',
      '--duration', '5'], 'flexarm plan: method ga: only for piezo_link'),
    (['quintic', '--robot', 'piezo_link', '--from', '0', '--to', '1', '--duration', '1',
      '--modes', 'm.yaml'], 'flexarm plan: --modes: only for method shaped, not quintic'),
    (['shaped', '--robot', 'piezo_link', '--from', '0', '--to', '1', '--duration', '1',
      '--modes', 'missing.yaml'], 'flexarm plan: --modes missing.yaml: No such file'),
    (['quintic', '--robot', 'no_robot', '--from', '0', '--to', '1', '--duration', '1'],
     "flexarm plan: "),
    (['ga', '--robot', 'piezo_link', '--from', '0', '--to', '1', '--duration', '1',
      '--population', '1'], 'flexarm plan: population'),
])
def test_plan_rejects_impossible_or_malformed_requests(argv, message, tmp_path, capsys,
                                                       monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(['plan', *argv, '--out', 'x.yaml']) == 2
    assert one_line_error(capsys, 'plan').startswith(message)
    assert not (tmp_path / 'x.yaml').exists()


def test_plan_refuses_to_overwrite_without_force(tmp_path, capsys):
    out = tmp_path / 'q.yaml'
    out.write_text('keep me')
    argv = ['plan', 'quintic', '--robot', 'piezo_link', '--from', '0', '--to', '1',
            '--duration', '1', '--out', str(out)]
    assert main(argv) == 2
    assert 'already exists (--force overwrites it)' in one_line_error(capsys, 'plan')
    assert out.read_text() == 'keep me'
    assert main([*argv, '--force']) == 0


def test_execute_rejects_a_malformed_file_before_any_dds(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text('format: flexarm-trajectory\nversion: 1\nrobot: piezo_link\n'
                   'method: quintic\nduration: 1.0\nshaper: null\ntrajectory:\n'
                   '  joint_names: [hub]\n  points:\n'
                   '    - {time_from_start: 0.0, positions: [0.0], velocities: [0.0], '
                   'accelerations: [0.0]}\n'
                   '    - {time_from_start: 1.0, positions: [9.0], velocities: [0.0], '
                   'accelerations: [0.0]}\n')
    assert main(['execute', str(bad)]) == 2
    assert one_line_error(capsys, 'execute') == (
        f'flexarm execute: {bad}: trajectory.points[1].positions[0] = 9 rad (joint hub): '
        'outside its limits [-3, 3] rad')


@pytest.mark.parametrize('argv,message', [
    (['--hold', '0'], '--hold 0: expected a value in (0, 60] s'),
    (['--threshold', '-1'], '--threshold -1: expected a value in [0, 10000] µε'),
    (['--start-tolerance', 'nan'], '--start-tolerance nan: expected a value in (0, 1] rad'),
    (['--record', '.'], '--record .: already exists (bags are never overwritten)'),
])
def test_execute_rejects_bad_options(argv, message, tmp_path, capsys):
    assert main(['execute', str(tmp_path / 'never_read.yaml'), *argv]) == 2
    assert one_line_error(capsys, 'execute') == f'flexarm execute: {message}'


def test_the_settling_band_is_at_least_five_gauge_noise_deviations():
    assert settle_threshold(build_plant('piezo_link'), 0.0) == 1.0     # noise 0.05 µε
    assert settle_threshold(build_plant('tudora3'), 0.0) == 2.5        # noise 0.5 µε
    assert settle_threshold(build_plant('tudora3'), 4.0) == 4.0


def test_the_hold_point_is_where_the_arm_can_brake_to_rest():
    L = controller_limits(build_plant('piezo_link'))      # 80 rad/s², ±3 rad
    q_stop, tau = stop_point([1.0], [4.0], L)
    assert q_stop[0] == pytest.approx(1.0 + 16.0 / 160.0)
    assert tau >= 0.1
    q_stop, _ = stop_point([2.95], [8.0], L)
    assert q_stop[0] == 3.0                                # never beyond a position limit
