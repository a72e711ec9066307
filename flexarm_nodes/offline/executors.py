"""Where a sweep's tasks run: one interface, ``map_tasks(fn, tasks, progress) -> results``
(in task order, whatever order the tasks finish in), on three runners:

- :class:`SerialRunner`: in this process, one after the other (``--workers 1``);
- :class:`ProcessPoolRunner`: a local ``concurrent.futures`` process pool (default: one
  worker per core), spawned children (never forked from a process that may hold threads or
  DDS state);
- :class:`DaskRunner`: an existing dask.distributed cluster at ``tcp://HOST:PORT``; every
  worker must be able to import flexarm (the same version as the client).

`fn` must be a module-level function and the tasks picklable. progress(done, total) is
called once before the first task ends (done = 0) and after each task ends. A task that
raises ends the sweep with :class:`SweepTaskError` naming the task index and the error; a
scheduler that cannot be reached is :class:`SchedulerError` (a ConfigError: a bad
``--dask`` address).
"""
from __future__ import annotations

import multiprocessing
import os
import re
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait
from typing import Any, Protocol

from flexarm_nodes.errors import ConfigError, FlexarmError

Progress = Callable[[int, int], None]

#: tcp://HOST:PORT (or tls://) — the scheduler address `dask scheduler` prints
_ADDRESS = re.compile(r'^(tcp|tls)://(\[[0-9a-fA-F:]+\]|[A-Za-z0-9._-]+):(\d{1,5})$')


class SchedulerError(ConfigError):
    """The Dask scheduler address is malformed or cannot be reached (one line)."""


class SweepTaskError(FlexarmError, RuntimeError):
    """A task of a sweep raised; the message names the task index and the error."""


class TaskRunner(Protocol):
    def map_tasks(self, fn: Callable[[Any], Any], tasks: Sequence[Any],
                  progress: Progress | None = None) -> list[Any]:
        """fn(task) for every task, results in task order (module docstring)."""


def _failed(index: int, err: BaseException) -> SweepTaskError:
    text = str(err).splitlines()[0] if str(err) else ''
    why = f'{type(err).__name__}: {text}' if text else type(err).__name__
    return SweepTaskError(f'task {index} failed: {why}')


def _tick(progress: Progress | None, done: int, total: int) -> None:
    if progress is not None:
        progress(done, total)


class SerialRunner:
    """Every task in this process, in order."""

    def map_tasks(self, fn, tasks, progress=None) -> list[Any]:
        out = []
        _tick(progress, 0, len(tasks))
        for i, task in enumerate(tasks):
            try:
                out.append(fn(task))
            except Exception as err:
                raise _failed(i, err) from err
            _tick(progress, i + 1, len(tasks))
        return out


class ProcessPoolRunner:
    """A local pool of `workers` spawned processes (default: os.cpu_count()). Raises
    ConfigError for workers < 1."""

    def __init__(self, workers: int | None = None) -> None:
        n = (os.cpu_count() or 1) if workers is None else workers
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise ConfigError(f'workers = {workers!r}: expected an integer >= 1')
        self.workers = n

    def map_tasks(self, fn, tasks, progress=None) -> list[Any]:
        total = len(tasks)
        _tick(progress, 0, total)
        if not total:
            return []
        results: list[Any] = [None] * total
        ctx = multiprocessing.get_context('spawn')
        ex = ProcessPoolExecutor(max_workers=min(self.workers, total), mp_context=ctx)
        try:
            index = {ex.submit(fn, t): i for i, t in enumerate(tasks)}
            pending, done_n = set(index), 0
            while pending:
                done, pending = wait(pending, return_when=FIRST_EXCEPTION)
                for fut in sorted(done, key=index.get):
                    err = fut.exception()
                    if err is not None:
                        raise _failed(index[fut], err) from err
                    results[index[fut]] = fut.result()
                    done_n += 1
                    _tick(progress, done_n, total)
        except BaseException:                 # a failed task, Ctrl-C: drop what has not run
            ex.shutdown(wait=True, cancel_futures=True)
            raise
        ex.shutdown(wait=True)
        return results


def check_address(address: str) -> str:
    """`address` if it reads tcp://HOST:PORT (or tls://) with a port in 1..65535, else
    SchedulerError."""
    m = _ADDRESS.match(address or '')
    if m is None or not 1 <= int(m.group(3)) <= 65535:
        raise SchedulerError(f'--dask {address!r}: expected tcp://HOST:PORT with a port in '
                             '1..65535 (the address `dask scheduler` prints)')
    return address


class DaskRunner:
    """Tasks on the dask.distributed cluster whose scheduler is at `address`; `timeout` [s]
    for the connection. Raises SchedulerError for a malformed address (here) or an
    unreachable scheduler (in map_tasks)."""

    def __init__(self, address: str, timeout: float = 10.0) -> None:
        self.address = check_address(address)
        if not (isinstance(timeout, (int, float)) and 0 < timeout <= 3600):
            raise ConfigError(f'timeout = {timeout!r}: expected a value in (0, 3600] [s]')
        self.timeout = float(timeout)

    def map_tasks(self, fn, tasks, progress=None) -> list[Any]:
        from distributed import Client, as_completed

        total = len(tasks)
        try:
            client = Client(self.address, timeout=self.timeout, set_as_default=False)
        except (OSError, TimeoutError) as err:
            why = str(err).splitlines()[0] if str(err) else type(err).__name__
            raise SchedulerError(f'--dask {self.address}: scheduler not reachable within '
                                 f'{self.timeout:g} s ({why})') from None
        try:
            _tick(progress, 0, total)
            futures = client.map(fn, list(tasks), pure=False)
            index = {f.key: i for i, f in enumerate(futures)}
            done_n = 0
            for fut in as_completed(futures, loop=client.loop):
                if fut.status == 'error':
                    err = fut.exception()
                    client.cancel(futures)
                    raise _failed(index[fut.key], err) from err
                done_n += 1
                _tick(progress, done_n, total)
            return client.gather(futures)
        finally:
            client.close()
