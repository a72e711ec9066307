"""`flexarm plan line` and `flexarm plan collocation` end to end: files written and loadable,
bad requests one line with exit 2 and nothing written."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.cli.main import main
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.trajectory_file import load
from flexarm_nodes.planning.collocation import flange_path

P1 = ['0', '0.3673', '1.0534', '0', '0.1501', '0']


def test_a_line_and_its_collocation_re_plan_are_written_and_load(tmp_path, capsys):
    line, col = tmp_path / 'line.yaml', tmp_path / 'col.yaml'
    assert main(['plan', 'line', '--robot', 'ind6', '--from', *P1, '--to-point', '1317', '0',
                 '294', '--out', str(line)]) == 0
    assert main(['plan', 'collocation', '--robot', 'ind6', '--original', str(line),
                 '--out', str(col)]) == 0
    out = capsys.readouterr().out
    assert 'IPOPT ok' in out and 'max path deviation (eq. 21)' in out
    p = build_plant('ind6')
    a, b = load(line, p), load(col, p)
    assert (a.method, b.method) == ('line', 'collocation')
    assert b.duration == pytest.approx(a.duration)
    ends = flange_path(p.model, 'flange_tip', b.trajectory.positions[[0, -1]])
    np.testing.assert_allclose(ends[1], [1.317, 0.0, 0.294], atol=2e-4)


@pytest.mark.parametrize('extra, message', [
    (['--nodes', '3'], '--nodes 3: expected an integer in [4, 40]'),
    (['--path-tolerance', '-1'], '--path-tolerance -1 mm: expected 0 (off) or a value in'),
    (['--model', 'no_such_robot'], '--model no_such_robot:'),
])
def test_bad_collocation_requests_are_one_line_and_write_nothing(tmp_path, capsys, extra,
                                                                  message):
    line, col = tmp_path / 'line.yaml', tmp_path / 'col.yaml'
    assert main(['plan', 'line', '--robot', 'ind6', '--from', *P1, '--to-point', '1317', '0',
                 '294', '--dt', '0.02', '--out', str(line)]) == 0
    capsys.readouterr()
    assert main(['plan', 'collocation', '--robot', 'ind6', '--original', str(line),
                 '--out', str(col), *extra]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and not col.exists()


@pytest.mark.parametrize('args, message', [
    (['line', '--robot', 'ind6', '--from', *P1], 'needs --from Q… (start joint positions) '
     'and --to-point'),
    (['line', '--robot', 'ind6', '--from', *P1, '--to-point', '3000', '0', '294'],
     'out of reach'),
    (['line', '--robot', 'ind6', '--from', *P1, '--to-point', '1317', '0', '294', '--speed',
      '0'], '--speed 0 mm/s: expected a value in [1, 5000] mm/s'),
    (['collocation', '--robot', 'ind6'], 'needs --original FILE'),
    (['quintic', '--robot', 'ind6', '--from', *P1], '--to: required for method quintic'),
])
def test_bad_line_requests_are_one_line(tmp_path, capsys, args, message):
    out = tmp_path / 'x.yaml'
    assert main(['plan', *args, '--out', str(out)]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and not out.exists()
