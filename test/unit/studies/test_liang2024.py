"""The [Liang2024] experiment on ind6 returns finite rows; its CLI refuses bad flags."""
from __future__ import annotations

import math

import pytest

from flexarm_nodes.cli.main import main
from flexarm_nodes.errors import ConfigError
from flexarm_studies.liang2024_experiment import LiangSettings, run_liang2024
from flexarm_studies.liang2024_text import liang2024_lines


def test_the_study_returns_four_finite_rows_and_prints_the_paper_beside_them():
    res = run_liang2024(LiangSettings(n_intervals=6, settle_window=1.0))
    names = [r.name for r in res.rows]
    assert names[:3] == ['original', 'collocation', 'ZV 8 Hz ζ 0.4'] and len(names) == 4
    for r in res.rows:
        assert math.isfinite(r.peak) and r.peak > 0 and math.isfinite(r.deviation)
    assert res.rows[0].added_time == 0.0 and res.rows[1].added_time == 0.0
    assert res.rows[2].added_time == pytest.approx(0.5 / (8 * math.sqrt(1 - 0.16)))
    text = '\n'.join(liang2024_lines(res))
    assert '-61.6 %' in text and '-70.9 %' in text


def test_bad_study_settings_name_the_value_and_the_range():
    with pytest.raises(ConfigError, match=r'ramp 5 s: expected a value in \[0.05, 1.5\] s'):
        LiangSettings(ramp=5)


@pytest.mark.parametrize('flag, value, message', [
    ('--liang-ramp', '5', '--liang-ramp 5 s: expected a value in [0.05, 1.5] s'),
    ('--liang-n', '2', '--liang-n 2: expected an integer in [4, 40]'),
    ('--liang-tolerance', '0', '--liang-tolerance 0 mm: expected a value in [0.001, 1000]'),
])
def test_the_cli_refuses_bad_flags_with_exit_2(capsys, flag, value, message):
    assert main(['cascade', '--only', 'liang2024', flag, value]) == 2
    err = capsys.readouterr().err
    assert message in err and 'Traceback' not in err and len(err.strip().splitlines()) == 1
