"""The sweep executors' shared contract: results in task order, progress as tasks finish, a
failing task named by its index; a malformed or unreachable Dask address is one line.
(Task functions are the standard library's: a spawned worker imports them by name.)"""
from __future__ import annotations

import math
import socket

import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.offline.executors import (
    DaskRunner,
    ProcessPoolRunner,
    SchedulerError,
    SerialRunner,
    SweepTaskError,
    check_address,
)


@pytest.fixture(params=['serial', 'pool'])
def runner(request):
    return SerialRunner() if request.param == 'serial' else ProcessPoolRunner(2)


def test_results_come_in_task_order_with_progress(runner):
    ticks = []
    tasks = [9, 1, 400, 16, 0, 25]
    assert runner.map_tasks(math.isqrt, tasks, lambda d, n: ticks.append((d, n))) == \
        [3, 1, 20, 4, 0, 5]
    assert ticks == [(i, 6) for i in range(7)]


def test_a_failing_task_is_named_by_its_index(runner):
    with pytest.raises(SweepTaskError) as err:
        runner.map_tasks(math.sqrt, [4.0, -1.0, 9.0])
    text = str(err.value)                     # the message of math.sqrt(-1) per Python version
    assert text.startswith('task 1 failed: ValueError: ') and '\n' not in text


def test_no_tasks_no_workers():
    assert ProcessPoolRunner().map_tasks(math.isqrt, []) == []
    assert ProcessPoolRunner().workers >= 1


@pytest.mark.parametrize('workers', [0, -2, 1.5, True])
def test_pool_size_must_be_a_positive_integer(workers):
    with pytest.raises(ConfigError, match=f'workers = {workers!r}: expected an integer >= 1'):
        ProcessPoolRunner(workers)


@pytest.mark.parametrize('address', ['127.0.0.1:8786', 'tcp://127.0.0.1', 'http://h:1',
                                     'tcp://127.0.0.1:0', 'tcp://127.0.0.1:70000', ''])
def test_a_malformed_address_is_refused(address):
    with pytest.raises(SchedulerError) as err:
        DaskRunner(address)
    assert str(err.value) == f'--dask {address!r}: expected tcp://HOST:PORT with a port in ' \
        '1..65535 (the address `dask scheduler` prints)'


def test_addresses_dask_prints_are_accepted():
    for a in ('tcp://127.0.0.1:8786', 'tcp://node-3.cluster:40000', 'tls://[::1]:8786'):
        assert check_address(a) == a


def test_an_unreachable_scheduler_is_one_line():
    with socket.socket() as s:               # a loopback port nobody listens on
        s.bind(('127.0.0.1', 0))
        port = s.getsockname()[1]
    with pytest.raises(SchedulerError) as err:
        DaskRunner(f'tcp://127.0.0.1:{port}', timeout=1.0).map_tasks(math.isqrt, [1])
    text = str(err.value)
    assert text.startswith(f'--dask tcp://127.0.0.1:{port}: scheduler not reachable within 1 s')
    assert '\n' not in text
