"""`flexarm sweep`: bad input exits 2 with one line and writes nothing; a failing task exits
1 naming it; end to end in this process, the table, the PNG and the summary."""
from __future__ import annotations

import socket

import pytest

from flexarm_nodes.cli.main import main
from flexarm_nodes.offline.sweep_table import read_csv
from flexarm_nodes.paths import config_dir

SMALL = str(config_dir() / 'sweeps' / 'ga_restarts_small.yaml')


def _one_line_error(capsys) -> str:
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'Traceback' not in err
    return err.strip()


@pytest.mark.parametrize('extra, message', [
    (['--workers', '0'], 'flexarm sweep: --workers 0: expected an integer in 1 .. 512'),
    (['--dask', 'localhost:8786'], "flexarm sweep: --dask 'localhost:8786': expected "
     'tcp://HOST:PORT with a port in 1..65535 (the address `dask scheduler` prints)'),
    (['--dask', 'tcp://127.0.0.1:8786', '--workers', '2'], 'flexarm sweep: --workers 2: only '
     "for the local pool (with --dask the cluster's workers run the tasks)"),
    (['--dask', 'tcp://127.0.0.1:8786', '--timeout', '0'],
     'flexarm sweep: --timeout 0: expected a value in (0, 3600] s'),
])
def test_bad_options_exit_2_and_write_nothing(extra, message, tmp_path, capsys):
    out = tmp_path / 'run'
    assert main(['sweep', SMALL, '--out', str(out), *extra]) == 2
    assert _one_line_error(capsys) == message
    assert not out.exists()


def test_a_bad_spec_exits_2_naming_the_field(tmp_path, capsys):
    spec = tmp_path / 'bad.yaml'
    spec.write_text('kind: delay_map\ndelays: [0, 99]\nq0: [1.0e+8]\nr: [1]\n')
    assert main(['sweep', str(spec), '--out', str(tmp_path / 'run')]) == 2
    assert _one_line_error(capsys) == ('flexarm sweep: bad.yaml: delays[1] = 99: expected an '
                                       'integer in [0, 50] [samples]')
    assert main(['sweep', str(tmp_path / 'none.yaml'), '--out', str(tmp_path / 'run')]) == 2
    assert 'none.yaml: No such file or directory' in _one_line_error(capsys)
    assert not (tmp_path / 'run').exists()


def test_out_must_be_a_new_folder(tmp_path, capsys):
    (tmp_path / 'results.csv').write_text('x\n')
    assert main(['sweep', SMALL, '--out', str(tmp_path)]) == 2
    assert _one_line_error(capsys) == (f'flexarm sweep: --out {tmp_path}: results.csv exists '
                                       '(choose a new folder)')
    f = tmp_path / 'file'
    f.write_text('')
    assert main(['sweep', SMALL, '--out', str(f)]) == 2
    assert 'exists and is not a folder' in _one_line_error(capsys)


def test_out_is_required(capsys):
    with pytest.raises(SystemExit) as err:
        main(['sweep', SMALL])
    assert err.value.code == 2
    assert 'the following arguments are required: --out' in capsys.readouterr().err


def test_an_unreachable_scheduler_exits_2(tmp_path, capsys):
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        port = s.getsockname()[1]
    assert main(['sweep', SMALL, '--out', str(tmp_path / 'run'), '--dask',
                 f'tcp://127.0.0.1:{port}', '--timeout', '1']) == 2
    assert _one_line_error(capsys).startswith(
        f'flexarm sweep: --dask tcp://127.0.0.1:{port}: scheduler not reachable within 1 s')


def test_a_failing_task_exits_1_naming_it(tmp_path, capsys, monkeypatch):
    import flexarm_studies.sweep_tasks as tasks

    def broken(task):
        if task.index == 2:
            raise FloatingPointError('diverged')
        return {'restart': task.index}
    monkeypatch.setattr(tasks, 'run_task', broken)
    assert main(['sweep', SMALL, '--out', str(tmp_path / 'run'), '--workers', '1']) == 1
    assert capsys.readouterr().err.splitlines()[-1] == \
        'flexarm sweep: task 2 failed: FloatingPointError: diverged'
    assert not (tmp_path / 'run' / 'results.csv').exists()


def test_end_to_end_in_this_process(tmp_path, capsys):
    out = tmp_path / 'run'
    assert main(['sweep', SMALL, '--out', str(out), '--workers', '1']) == 0
    text = capsys.readouterr().out
    assert text.startswith('sweep ga_restarts_small: ga_restarts, 4 tasks, base seed 0, on '
                           'this process')
    assert '4 GA restarts: fitness / quintic best' in text
    assert 'settling to 1 µε after the move [s]: best' in text
    rows = read_csv(out / 'results.csv')
    assert [r['restart'] for r in rows] == [0, 1, 2, 3]
    assert all(0 < r['fitness_ratio'] <= 1.0 for r in rows)
    assert (out / 'ga_restarts.png').read_bytes()[:8] == b'\x89PNG\r\n\x1a\n'
    assert f'written: {out / "results.csv"}' in text
