"""`flexarm robots` and `flexarm demo` end to end (in-process parts; DDS runs are in
test/integration)."""
import re

import pytest

from flexarm_nodes.cli.main import main


def test_robots_lists_every_shipped_robot(capsys):
    from flexarm_nodes.paths import shipped_robots

    assert main(['robots']) == 0
    out = capsys.readouterr().out
    for name in shipped_robots():
        assert re.search(rf'^{name}\s+joints \d', out, re.M)


def test_robots_name_measures_free_decay_next_to_the_closed_form(capsys):
    assert main(['robots', 'piezo_link']) == 0
    out = capsys.readouterr().out
    rows = re.findall(r'^\s+(\d)\s+([\d.]+)\s+([\d.]+)\s+([\d.]+)\s+(-?[\d.]+)%', out, re.M)
    assert len(rows) == 3
    for _, decay, lin, ref, _err in rows:
        assert float(decay) == pytest.approx(float(ref), rel=2e-3)  # within 0.2 %
        assert float(lin) == pytest.approx(float(ref), rel=1e-3)


def test_unknown_robot_is_exit_2_one_line(capsys):
    assert main(['robots', 'nope']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "robot 'nope' not found" in err[0]


def test_demo_without_dds_prints_frequencies_and_rtf(capsys):
    assert main(['demo', '--quick', '--robot', 'piezo_link', '--no-dds']) == 0
    out = capsys.readouterr().out
    assert 'Euler-Bernoulli' in out and re.search(r'real-time factor [\d.]+x', out)
    assert re.search(r'summary: piezo_link_rtf=[\d.]+', out)


def test_demo_rejects_bad_sim_seconds(capsys):
    assert main(['demo', '--sim-seconds', '0']) == 2
    assert '--sim-seconds' in capsys.readouterr().err
