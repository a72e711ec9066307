"""The machine's own timing floor: how late a SCHED_FIFO thread wakes from a periodic sleep.

A cyclictest in miniature: one process per CPU, pinned to it, at SCHED_FIFO `priority`
(normal scheduling if that is refused), sleeps to absolute deadlines every `period` for
`duration` seconds and records how late each wake-up came. Nothing else of ours runs
meanwhile, so wake-ups later than 1-2 ms are the machine (a VM's host preempting its vCPU,
kernel work) - a floor under any 500 Hz loop here, Python or not. bench/cascade.py prints it
next to the cascade's late cycles.

    .venv/bin/python bench/timer_floor.py [--duration 10] [--period-us 500] [--priority 50]
"""
from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import sys
import time

THRESHOLDS_MS = (0.5, 1.0, 2.0)


def _measure(cpu: int, period: float, duration: float, priority: int, out) -> None:
    try:
        os.sched_setaffinity(0, {cpu})
    except OSError:
        pass
    fifo = False
    if priority > 0:
        try:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
            fifo = True
        except PermissionError:
            pass
    n = int(duration / period)
    late = [0.0] * n
    target = time.monotonic() + period
    for k in range(n):
        d = target - time.monotonic()
        if d > 0:
            time.sleep(d)
        late[k] = time.monotonic() - target
        target += period
    late_ms = sorted(v * 1e3 for v in late)
    out.put((cpu, fifo, n, late_ms[n // 2], late_ms[-1],
             [sum(1 for v in late_ms if v > t) for t in THRESHOLDS_MS]))


def measure_floor(duration: float = 10.0, period: float = 0.0005,
                  priority: int = 50) -> list[tuple]:
    """Per CPU (all measured at once): (cpu, fifo?, wake-ups, median late ms, max late ms,
    counts later than each of THRESHOLDS_MS)."""
    ctx = mp.get_context('fork')
    q = ctx.Queue()
    procs = [ctx.Process(target=_measure, args=(cpu, period, duration, priority, q))
             for cpu in sorted(os.sched_getaffinity(0))]
    for p in procs:
        p.start()
    rows = [q.get(timeout=duration + 60) for _ in procs]
    for p in procs:
        p.join()
    return sorted(rows)


def describe(rows, duration: float) -> list[str]:
    lines = []
    for cpu, fifo, n, med, mx, counts in rows:
        over = ', '.join(f'>{t:g} ms: {c}' for t, c in zip(THRESHOLDS_MS, counts))
        lines.append(f'  cpu{cpu} ({"SCHED_FIFO" if fifo else "normal scheduling"}): {n} '
                     f'wake-ups in {duration:g} s, late median {med:.3f} ms, max {mx:.2f} ms; '
                     f'{over}')
    return lines


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--duration', type=float, default=10.0)
    ap.add_argument('--period-us', type=float, default=500.0)
    ap.add_argument('--priority', type=int, default=50)
    args = ap.parse_args()
    rows = measure_floor(args.duration, args.period_us * 1e-6, args.priority)
    print(f'timer wake-up lateness, period {args.period_us:g} µs, every CPU at once:')
    print('\n'.join(describe(rows, args.duration)))
    worst = max(r[5][1] for r in rows)
    print(f'floor_wakeups_over_1ms_per_cpu_max={worst} per {args.duration:g} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
