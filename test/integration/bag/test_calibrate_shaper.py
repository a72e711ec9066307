"""identify → calibrate-shaper on a simulated piezo_link run (in process, no DDS): the YAML
`flexarm identify` writes is what `flexarm calibrate-shaper` reads."""
from __future__ import annotations

import pytest

from flexarm_nodes.cli.main import main

pytestmark = pytest.mark.ros  # the sample bag is serialised with rclpy


def test_calibrate_shaper_reads_what_identify_writes(tmp_path, capsys):
    from flexarm_nodes.cli.sample_bag import write_sample_bag

    truth = write_sample_bag(tmp_path / 'run', poses=(0.3, 1.0), rest_s=4.0)
    modes = tmp_path / 'modes.yaml'
    assert main(['identify', str(tmp_path / 'run'), '--out', str(modes)]) == 0
    capsys.readouterr()
    assert main(['calibrate-shaper', str(modes), '--out', str(tmp_path / 'cal')]) == 0
    text = capsys.readouterr().out
    f = float(text.split('modes: ')[1].split(' Hz')[0])
    assert f == pytest.approx(truth['frequencies'][0], rel=0.02)
    assert 'recommended: ' in text
    assert (tmp_path / 'cal' / 'shaper_calibration.png').is_file()
