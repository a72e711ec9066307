"""flexarm report on simulated runs: table, Markdown and the six PNGs; bad input exits 2."""
from __future__ import annotations

import pytest

from flexarm_nodes.cli.main import main

pytestmark = pytest.mark.ros


def test_report_with_compare_writes_markdown_and_plots(tmp_path, capsys):
    from flexarm_nodes.cli.sample_bag import write_sample_bag

    write_sample_bag(tmp_path / 'fast', poses=(0.5,), move_s=0.4, rest_s=3.0)
    write_sample_bag(tmp_path / 'slow', poses=(0.5,), move_s=1.0, rest_s=2.4)
    out = tmp_path / 'rep'
    assert main(['report', str(tmp_path / 'fast'), '--compare', str(tmp_path / 'slow'),
                 '--out', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'RMS ratio slow/fast' in text and 'root_gauge' in text
    names = {p.name for p in out.glob('*.png')}
    assert names == {'joint_angles.png', 'velocity_reference.png', 'strain.png',
                     'pzt_voltage.png', 'controllability.png', 'strain_spectrum.png'}
    md = (out / 'report.md').read_text()
    assert '![strain](strain.png)' in md
    ratio = float(md.split('| root_gauge |')[1].split('|')[4])
    assert 0 < ratio < 1  # the slower move leaves less residual vibration


def test_report_on_garbage_exits_2(tmp_path, capsys):
    (tmp_path / 'metadata.yaml').write_text(': : :')
    assert main(['report', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith('flexarm report: ') and err.count('\n') == 1
