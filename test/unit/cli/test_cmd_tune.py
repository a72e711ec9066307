"""`flexarm tune` and `flexarm cascade`: exit codes and one-line errors."""
from flexarm_nodes.cli.main import main


def test_bad_values_exit_2_with_a_reason(capsys):
    assert main(['tune', 'piezo_link', '--k-max', '-1']) == 2
    assert '--k-max -1.0: must be > 0' in capsys.readouterr().err
    assert main(['tune', 'tudora3', '--q', '0', '0']) == 2
    assert 'needs 3 values' in capsys.readouterr().err
    assert main(['tune', 'no_such_robot']) == 2
    assert 'not found' in capsys.readouterr().err


def test_tune_prints_gains_and_decay(capsys, tmp_path):
    out = tmp_path / 'gains.yaml'
    assert main(['tune', 'piezo_link', '--population', '4', '--generations', '1',
                 '--duration', '2', '--accel-max', '5', '--out', str(out)]) == 0
    text = capsys.readouterr().out
    assert 'k_1,1 (hub <- root_gauge) =' in text and 'decay rate' in text
    assert 'strain_gains' in out.read_text()


def test_cascade_prints_the_eampc_study_under_the_papers_short_name(capsys):
    assert main(['cascade', '--only', 'tudora']) == 0
    out = capsys.readouterr().out
    assert out.startswith('[EAMPC] / tudora3:')  # docs/architecture.md, References
    assert 'q2 = -1.571 rad (|cos q2| = 0.00)' in out and 'strain_feedback' in out
    assert main(['cascade', '--lqr-q0', '-1']) == 2
