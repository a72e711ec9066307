"""[DelayKF] disturbance-input study (`flexarm_studies/delaykf_disturbance.py`) on a tiny
grid, and its excitation shapes."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_studies import delaykf_disturbance as dd


def test_two_tone_is_the_sum_of_two_unit_sines():
    d = dd.excitation('two_tone', (2.0, 5.0), 0.5)
    for t in (0.0, 0.013, 0.1, 1.234):
        assert d(t)[0] == pytest.approx(0.5 * (math.sin(4 * math.pi * t)
                                               + math.sin(10 * math.pi * t)))


def test_noise_is_held_per_sample_with_the_asked_std_and_seeded():
    tone = dd.excitation('two_tone', (2.0, 5.0), 1.0, dt=0.002, duration=20.0)
    noisy = dd.excitation('two_tone_noise', (2.0, 5.0), 1.0, noise_ratio=0.5, dt=0.002,
                          duration=20.0, seed=3)
    again = dd.excitation('two_tone_noise', (2.0, 5.0), 1.0, noise_ratio=0.5, dt=0.002,
                          duration=20.0, seed=3)
    ts = np.arange(10000) * 0.002
    n = np.array([noisy(t)[0] - tone(t)[0] for t in ts])
    assert np.std(n) == pytest.approx(0.5, rel=0.05) and abs(np.mean(n)) < 0.02
    # held over a sample: the same noise value at t_k and t_k + dt/2
    assert noisy(0.0101)[0] - tone(0.0101)[0] == pytest.approx(n[5])
    assert noisy(1.0)[0] == again(1.0)[0]


def test_bad_settings_name_the_value_and_the_range():
    with pytest.raises(ConfigError, match=r"shape = 'square'"):
        dd.excitation('square', (1.0, 2.0), 1.0)
    with pytest.raises(ConfigError, match=r"inputs = \['hub'\]"):
        dd.DisturbanceStudySettings(inputs=('hub',), amplitudes=(1.0,))
    with pytest.raises(ConfigError, match='delays'):
        dd.DisturbanceStudySettings(delays=(-1,))
    with pytest.raises(ConfigError, match='amplitudes'):
        dd.DisturbanceStudySettings(amplitudes=(1.0,))


def test_tiny_grid_gives_finite_rows_and_verdicts_for_every_input():
    s = dd.DisturbanceStudySettings(delays=(0, 1), sample_times=(0.005,), duration=0.6,
                                    settle=0.2)
    seen = []
    rows = dd.run_study(s, lambda i, note: seen.append(i))
    assert len(rows) + 3 * 2 == dd.n_runs(s) == len(seen)       # + one 'off' per shape
    assert {r.excitation_input for r in rows} == {'joint_torque', 'pzt', 'tip_force'}
    assert all(math.isfinite(r.ratio) and r.ratio > 0 and 0 <= r.peak_voltage <= 150.0
               for r in rows)
    v = dd.verdicts(rows)
    assert [x.excitation_input for x in v] == ['joint_torque', 'pzt', 'tip_force']
    text = '\n'.join(dd.study_lines(rows, s))
    assert 'pzt (10 V per tone), dT = 5 ms' in text and 'claim' in text


def test_the_command_runs_the_study_and_prints_the_verdicts(monkeypatch, capsys):
    from flexarm_nodes.cli.main import main

    real = dd.DisturbanceStudySettings
    tiny = dict(delays=(0, 3), sample_times=(0.005,), duration=0.4, settle=0.1)
    monkeypatch.setattr(dd, 'DisturbanceStudySettings',
                        lambda **kw: real(**{**tiny, **kw}))
    assert main(['cascade', '--only', 'fem-disturbance']) == 0
    cap = capsys.readouterr()
    assert cap.out.startswith('[DelayKF] / fem_link: RMS(tip accel)')
    assert cap.out.count('claim') == 2 * 3                           # two claims, 3 inputs
    assert 'runs [' in cap.err                                       # the progress bar
    assert main(['cascade', '--only', 'fem-disturbance', '--lqr-q0', '-1']) == 2
