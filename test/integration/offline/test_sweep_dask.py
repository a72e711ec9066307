"""`flexarm sweep` on a real dask.distributed cluster (a LocalCluster of two worker processes
on loopback, no ROS): the same spec gives the same table, bit for bit, as the local process
pool, through the executors and through the CLI's `--dask` end to end."""
from __future__ import annotations

import ipaddress

import psutil
import pytest

from flexarm_nodes.cli.main import main
from flexarm_nodes.offline.executors import DaskRunner, ProcessPoolRunner
from flexarm_nodes.offline.sweep_spec import load_sweep_spec
from flexarm_nodes.offline.sweep_table import read_csv, same_tables
from flexarm_nodes.paths import config_dir
from flexarm_studies.sweep_tasks import build_tasks, run_task

SWEEPS = config_dir() / 'sweeps'


def _listening(proc: psutil.Process) -> set[tuple[str, int]]:
    return {(c.laddr.ip, c.laddr.port) for c in proc.net_connections(kind='inet')
            if c.status == psutil.CONN_LISTEN}


#: TCP sockets this test process listened on before the cluster started (other tests' own)
_BEFORE: set[tuple[str, int]] = set()


@pytest.fixture(scope='module')
def cluster():
    from distributed import LocalCluster

    _BEFORE.update(_listening(psutil.Process()))
    with LocalCluster(host='127.0.0.1', n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, scheduler_port=0) as c:
        yield c


def test_the_cluster_listens_on_loopback_only(cluster):
    """Scheduler and nannies (in this process) and the workers (its children): every socket
    they listen on is a loopback one (a `dask scheduler --no-dashboard` listened on 0.0.0.0)."""
    assert cluster.scheduler_address.startswith('tcp://127.0.0.1:')
    info = cluster.scheduler_info
    assert len(info['workers']) == 2
    for address, w in info['workers'].items():
        assert address.startswith('tcp://127.0.0.1:')
        assert w['nanny'].startswith('tcp://127.0.0.1:')
    me = psutil.Process()
    new = _listening(me) - _BEFORE
    for child in me.children(recursive=True):
        new |= _listening(child)
    assert len(new) >= 5                      # scheduler, 2 nannies, 2 workers
    assert all(ipaddress.ip_address(ip).is_loopback for ip, _ in new), new


@pytest.mark.parametrize('name', ['ga_restarts_small', 'delay_map_small'])
def test_dask_gives_the_process_pools_table(cluster, name):
    tasks = build_tasks(load_sweep_spec(SWEEPS / f'{name}.yaml'))
    ticks = []
    on_dask = DaskRunner(cluster.scheduler_address).map_tasks(
        run_task, tasks, lambda done, total: ticks.append(done))
    in_pool = ProcessPoolRunner(2).map_tasks(run_task, tasks)
    assert same_tables(on_dask, in_pool)
    assert ticks == list(range(len(tasks) + 1))
    assert len({r['seed'] for r in on_dask}) == (len(tasks) if name.startswith('ga') else 1)


def test_the_cli_on_the_cluster_writes_the_pools_table(cluster, tmp_path, capsys):
    spec = str(SWEEPS / 'model_error_small.yaml')
    address = cluster.scheduler_address
    assert main(['sweep', spec, '--dask', address, '--out', str(tmp_path / 'dask')]) == 0
    text = capsys.readouterr().out
    assert text.startswith(f'sweep model_error_small: model_error, 6 tasks, base seed 0, on '
                           f'Dask {address}')
    assert 'the GA move leaves less residual energy than the quintic in' in text
    assert main(['sweep', spec, '--workers', '2', '--out', str(tmp_path / 'pool')]) == 0
    dask_csv, pool_csv = tmp_path / 'dask' / 'results.csv', tmp_path / 'pool' / 'results.csv'
    assert dask_csv.read_bytes() == pool_csv.read_bytes()
    rows = read_csv(dask_csv)
    assert [r['draw'] for r in rows] == list(range(6))
    assert (tmp_path / 'dask' / 'model_error.png').read_bytes()[:4] == b'\x89PNG'
