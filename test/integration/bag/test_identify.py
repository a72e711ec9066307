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


def test_identify_tudora3_two_planes_per_pose(tmp_path):
    """tudora3: gauge1 sees plane 1 (≈ 2.5 Hz), gauge2 plane 2 (≈ 4 Hz); the frequencies
    depend on the pose and are identified per resting pose."""
    from flexarm_nodes.cli.sample_bag import write_sample_bag
    from flexarm_nodes.paths import robot_file

    def ratios(node):
        if isinstance(node, dict):
            return [v for k, v in node.items() if k == 'damping_ratio'] + \
                [r for v in node.values() for r in ratios(v)]
        if isinstance(node, list):
            return [r for v in node for r in ratios(v)]
        return []

    (zeta,) = set(ratios(yaml.safe_load(robot_file('tudora3').read_text())))
    truth = write_sample_bag(tmp_path / 'run', robot='tudora3', poses=(-0.5, 0.3),
                             move_s=0.8, rest_s=4.0)
    out = tmp_path / 'modes.yaml'
    assert main(['identify', str(tmp_path / 'run'), '--out', str(out)]) == 0
    modes = yaml.safe_load(out.read_text())['identified_modes']['modes']
    assert len(modes) == 4
    for m in modes:
        pose = round(m['joint_positions'][0], 1)
        plane = {'gauge1': 0, 'gauge2': 1}[m['channel']]
        assert m['frequency_hz'] == pytest.approx(truth['at_pose'][pose][plane], rel=0.02)
        assert m['damping_ratio'] == pytest.approx(zeta, rel=0.15)


def test_identify_on_a_foreign_path_exits_2(tmp_path, capsys):
    assert main(['identify', str(tmp_path)]) == 2
    assert capsys.readouterr().err.count('\n') == 1
