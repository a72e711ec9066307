"""`flexarm sweep SPEC.yaml --out DIR [--dask tcp://HOST:PORT] [--workers N]`: a batch
study (GA restarts, the [DelayKF] delay × Q0 × R map, Monte Carlo over model error) on a
local process pool or an existing Dask cluster; DIR/results.csv (and results.parquet with
pyarrow), DIR/<kind>.png and a summary (docs/sweeps.md)."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

from flexarm_nodes.errors import ConfigError

RESULTS = 'results.csv'


def register(sub) -> None:
    p = sub.add_parser('sweep', help='run a batch study on a process pool or a Dask cluster',
                       description='Run the tasks of a sweep spec (kind ga_restarts, '
                       'delay_map or model_error; docs/sweeps.md) on a local process pool '
                       '(default) or on an existing dask.distributed cluster, then write '
                       f'DIR/{RESULTS} (and results.parquet if pyarrow is installed), '
                       'DIR/<kind>.png and print a summary. The same spec gives the same '
                       'table on any executor.')
    p.add_argument('spec', metavar='SPEC.yaml', help='the sweep spec (config/sweeps/*.yaml)')
    p.add_argument('--out', metavar='DIR', required=True,
                   help=f'folder for {RESULTS} and the PNG (must not hold a {RESULTS})')
    p.add_argument('--dask', metavar='tcp://HOST:PORT', default='',
                   help='the scheduler of an existing Dask cluster (`dask scheduler` prints '
                   'it); every worker must import flexarm')
    p.add_argument('--workers', type=int, default=None, metavar='N',
                   help='local pool size, 1 .. 512 (default: one per core; 1: in this '
                   'process)')
    p.add_argument('--timeout', type=float, default=10.0, metavar='S',
                   help='seconds to reach the Dask scheduler, (0, 3600] (default 10)')
    p.set_defaults(func=run)


def _runner(args: argparse.Namespace):
    from flexarm_nodes.offline.executors import DaskRunner, ProcessPoolRunner, SerialRunner

    if args.dask:
        if args.workers is not None:
            raise ConfigError(f'--workers {args.workers}: only for the local pool (with '
                              '--dask the cluster\'s workers run the tasks)')
        if not 0 < args.timeout <= 3600:
            raise ConfigError(f'--timeout {args.timeout:g}: expected a value in (0, 3600] s')
        return DaskRunner(args.dask, args.timeout)
    if args.workers is not None and not 1 <= args.workers <= 512:
        raise ConfigError(f'--workers {args.workers}: expected an integer in 1 .. 512')
    if args.workers == 1:
        return SerialRunner()
    return ProcessPoolRunner(args.workers)


def _out_dir(out: Path) -> Path:
    if out.exists() and not out.is_dir():
        raise ConfigError(f'--out {out}: exists and is not a folder')
    if (out / RESULTS).exists():
        raise ConfigError(f'--out {out}: {RESULTS} exists (choose a new folder)')
    return out


def run(args: argparse.Namespace) -> int:
    from flexarm_nodes.cli.progress_bar import ProgressBar
    from flexarm_nodes.cli.sweep_plot import write_sweep_png
    from flexarm_nodes.offline.executors import SweepTaskError
    from flexarm_nodes.offline.sweep_spec import SweepKind, load_sweep_spec, task_count
    from flexarm_nodes.offline.sweep_table import write_csv, write_parquet
    from flexarm_studies.sweep_summary import summary_lines
    from flexarm_studies.sweep_tasks import build_tasks, nominal_ga_move, run_task

    spec = load_sweep_spec(args.spec)            # everything is checked before any work
    runner = _runner(args)
    out = _out_dir(Path(args.out))
    where = f'Dask {args.dask}' if args.dask else (
        'this process' if args.workers == 1 else f'{runner.workers} local processes')
    print(f'sweep {spec.name}: {spec.kind.value}, {task_count(spec)} tasks, base seed '
          f'{spec.seed}, on {where}')
    ga = None
    if spec.kind is SweepKind.MODEL_ERROR and 'ga' in spec.study.moves:
        s = spec.study
        bar = ProgressBar(s.generations + 1, 'nominal GA')
        ga = nominal_ga_move(spec, lambda g, best, mean: bar.update(g + 1, f'best={best:.3e}'))
        bar.close()
    tasks = build_tasks(spec, ga)
    bar = ProgressBar(len(tasks), spec.kind.value)
    try:
        rows = runner.map_tasks(run_task, tasks, lambda done, total: bar.update(done))
    except SweepTaskError as err:
        bar.close()
        print(f'flexarm sweep: {err}', file=sys.stderr)
        return 1
    bar.close()
    try:
        out.mkdir(parents=True, exist_ok=True)
        written = [write_csv(rows, out / RESULTS)]
        pq = write_parquet(rows, out / 'results.parquet')
        written += [pq] if pq is not None else []
        written.append(write_sweep_png(spec.kind, rows, out / f'{spec.kind.value}.png',
                                       spec.description))
    except OSError as err:
        raise ConfigError(f'--out {out}: {err.strerror or err}') from None
    for line in summary_lines(spec.kind, rows):
        print(line)
    print('written: ' + ', '.join(str(p) for p in written))
    return 0
