"""[OptPZT] Table 3 study and `flexarm cascade --only table3`, on a tiny GA."""
from __future__ import annotations

import math

import pytest

from flexarm_nodes.cli.main import main
from flexarm_nodes.offline import shapers
from flexarm_nodes.offline.optimisers import GaSettings
from flexarm_studies.optpzt_table3 import SHAPER_KINDS, Table3Settings, run_table3
from flexarm_studies.optpzt_table3_text import table3_lines

TINY = GaSettings(population=6, generations=2)


@pytest.fixture(scope='module')
def result():
    return run_table3(Table3Settings(ga=TINY, horizon=12.0))


def test_every_row_of_both_cases_is_there_with_finite_figures(result):
    moves = [('quintic', False), ('quintic', True), ('GA', False), ('GA', True),
             *((k, False) for k in SHAPER_KINDS)]
    for case in ('a', 'b'):
        assert [(r.move, r.pzt) for r in result.rows if r.case == case] == moves
    for r in result.rows:
        assert all(math.isfinite(x) for x in (r.residual_peak, r.residual_percent,
                                              r.settling, r.added, r.peak_voltage))
        assert r.residual_peak >= 0 and r.settling >= 0
    for case in ('a', 'b'):
        assert result.row(case, 'quintic').residual_percent == pytest.approx(100.0)
        assert result.row(case, 'GA', True).added == 0.0


def test_shaped_rows_add_the_shapers_duration(result):
    f, zeta = result.design_mode
    assert f == pytest.approx(3.894, abs=1e-3) and zeta == pytest.approx(0.023)
    for kind in SHAPER_KINDS:
        length = shapers.design(kind, f, zeta, result.settings.vtol).duration
        for case in ('a', 'b'):
            assert result.row(case, kind).added == pytest.approx(length, abs=1e-12)


def test_the_text_puts_the_papers_values_beside_both_cases(result):
    lines = table3_lines(result)
    ga_pzt = next(line for line in lines if line.lstrip().startswith('GA + PZT'))
    assert ga_pzt.count('|') == 3 and ga_pzt.endswith('0.72 V (<10 %)   2.3 s')
    assert next(line for line in lines if line.lstrip().startswith('quintic ')).endswith('9.5 s')


def test_the_command_prints_the_table_and_rejects_bad_values(capsys):
    assert main(['cascade', '--only', 'table3', '--population', '6', '--generations', '1']) == 0
    cap = capsys.readouterr()
    assert cap.out.startswith('[OptPZT] Table 3 / piezo_link')
    assert 'ZVD-shaped quintic' in cap.out and '(b) rig' in cap.out
    assert 'GA [' in cap.err                                        # the progress bar
    assert main(['cascade', '--only', 'table3', '--rig-freq-scale', '3']) == 2
    err = capsys.readouterr()
    assert err.err.strip() == ('flexarm cascade: --rig-freq-scale = 3.0: expected a value in '
                               '[0.5, 2]')
    assert err.out == ''
    assert main(['cascade', '--only', 'table3', '--population', '2']) == 2
    assert '--population = 2: expected an integer >= 4' in capsys.readouterr().err
