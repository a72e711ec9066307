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


def test_robots_ind6_prints_the_modes_per_pose_next_to_the_closed_forms(capsys):
    assert main(['robots', 'ind6']) == 0
    out = capsys.readouterr().out
    assert re.search(r'^  test\*: q = \[0, 1.161, -0.5119, 0, 0.922, 0\] rad', out, re.M)
    blocks = re.findall(r'^  (\w+)\*?: q = .*\n((?:    .*\n){4})', out, re.M)
    assert [b[0] for b in blocks] == ['zero', 'p1', 'test']
    test = {line[4:46].strip(): [float(x) for x in line[46:].split()]
            for line in blocks[2][1].splitlines()}
    locked = test['coupled, motors locked']
    assert len(locked) == 6 and 7.0 < locked[0] < locked[1] < 9.5   # near 8 Hz (docs/ind6.md)
    # joint 1 (the base yaw) is the lowest mode there: coupled and closed form within 2 %
    assert test['closed form √(K_j/M_jj), joint j'][0] == pytest.approx(locked[0], rel=0.02)


def test_robots_bad_elastic_joint_file_is_exit_2_one_line(tmp_path, capsys):
    from flexarm_nodes.paths import robot_file

    bad = tmp_path / 'bad.yaml'
    bad.write_text(robot_file('ind6').read_text().replace('stiffness: 1.2e+5', 'stiffness: 0'))
    assert main(['robots', str(bad)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'joints[0].elasticity.stiffness = 0.0: must be > 0' in err[0]
