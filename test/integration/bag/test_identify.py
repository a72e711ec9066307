"""identify on simulated runs: frequencies within 2 %, damping within 15 % of the plant's."""
from __future__ import annotations

import pytest
import yaml

from flexarm_nodes.cli.main import main

pytestmark = pytest.mark.ros


def test_identify_piezo_link_free_decay_from_a_bag(tmp_path, capsys):
    from flexarm_nodes.cli.sample_bag import write_sample_bag
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.paths import robot_file

    truth = write_sample_bag(tmp_path / 'run', poses=(0.3, 1.0), rest_s=4.0)
    zeta = yaml.safe_load(robot_file('piezo_link').read_text())['link']['damping_ratio']
    assert build_plant('piezo_link', 0).natural_frequencies()[0] == truth['frequencies'][0]
    out = tmp_path / 'modes.yaml'
    assert main(['identify', str(tmp_path / 'run'), '--out', str(out)]) == 0
    modes = yaml.safe_load(out.read_text())['identified_modes']['modes']
    assert sorted(round(m['joint_positions'][0], 1) for m in modes) == [0.3, 1.0]
    for m in modes:
        assert m['channel'] == 'root_gauge'
        assert m['frequency_hz'] == pytest.approx(truth['frequencies'][0], rel=0.02)
        assert m['damping_ratio'] == pytest.approx(zeta, rel=0.15)
    assert 'root_gauge' in capsys.readouterr().out


def test_identify_on_a_foreign_path_exits_2(tmp_path, capsys):
    assert main(['identify', str(tmp_path)]) == 2
    assert capsys.readouterr().err.count('\n') == 1
