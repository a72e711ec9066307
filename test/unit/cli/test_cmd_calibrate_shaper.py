"""`flexarm calibrate-shaper`: table, recommendation and PNG from an identify YAML; malformed
input exits 2 with one line."""
from __future__ import annotations

import pytest
import yaml

from flexarm_nodes.cli.main import main
from flexarm_nodes.metrics.modal_id import ModeEstimate, modes_yaml


@pytest.fixture
def modes_file(tmp_path):
    """A YAML in the schema `flexarm identify` writes (built by its own writer)."""
    est = [ModeEstimate('root_gauge', (0.3,), 3.89, 0.023, 3.889, 40.0, 0.5, 4.0, 0.05),
           ModeEstimate('root_gauge', (1.0,), 3.89, 0.023, 3.889, 80.0, 5.0, 4.0, 0.05)]
    path = tmp_path / 'modes.yaml'
    path.write_text(yaml.safe_dump(modes_yaml(est, 'run.mcap'), sort_keys=False))
    return path


def test_table_recommendation_and_png(modes_file, tmp_path, capsys):
    out = tmp_path / 'cal'
    assert main(['calibrate-shaper', str(modes_file), '--out', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'modes: 3.8900 Hz zeta=0.0230 (root_gauge)' in text  # one mode, two poses
    rows = {line.split()[0]: line.split() for line in text.splitlines()
            if line.split() and line.split()[0] in ('ZV', 'ZVD', 'EI', '2HUMP_EI')}
    assert set(rows) == {'ZV', 'ZVD', 'EI', '2HUMP_EI'}
    assert rows['ZV'][1] == '2' and rows['2HUMP_EI'][1] == '4'
    assert rows['ZV'][3] == '0.00%' and rows['EI'][3] == '5.00%'
    assert 'recommended: ZVD (shortest shaper with at most 5 %' in text
    png = out / 'shaper_calibration.png'
    assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'


def test_png_defaults_to_the_yaml_folder(modes_file, capsys):
    assert main(['calibrate-shaper', str(modes_file), '--band', '0.3']) == 0
    assert 'worst ±30 %' in capsys.readouterr().out
    assert (modes_file.parent / 'shaper_calibration.png').is_file()


@pytest.mark.parametrize('content, message', [
    ('identified_modes: [1, 2', 'not valid YAML (line'),
    ('just a string', 'no identified_modes mapping'),
    ('identified_modes: {modes: [{frequency_hz: 0, damping_ratio: 0.1}]}',
     'modes[0]: frequency_hz = 0 outside'),
    ('identified_modes: {modes: [{frequency_hz: 3.0}]}', 'modes[0]: missing damping_ratio'),
])
def test_malformed_yaml_exits_2_with_one_line(tmp_path, capsys, content, message):
    bad = tmp_path / 'bad.yaml'
    bad.write_text(content)
    assert main(['calibrate-shaper', str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f'flexarm calibrate-shaper: {bad}: ') and err.count('\n') == 1
    assert message in err


def test_bad_options_and_missing_files_exit_2(modes_file, tmp_path, capsys):
    assert main(['calibrate-shaper', str(tmp_path / 'nope.yaml')]) == 2
    assert 'No such file' in capsys.readouterr().err
    assert main(['calibrate-shaper', str(modes_file), '--band', '0.05']) == 2
    assert '--band 0.05 outside [0.1, 0.9]' in capsys.readouterr().err
    assert main(['calibrate-shaper', str(modes_file), '--vtol', '0.5']) == 2
    assert 'vtol 0.5 outside [0.01, 0.1]' in capsys.readouterr().err
    assert main(['calibrate-shaper', str(modes_file), '--out', str(modes_file)]) == 2
    assert 'exists and is not a directory' in capsys.readouterr().err
