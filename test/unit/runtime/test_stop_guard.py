"""The stop guard (runtime/stop_guard.py): a stop signal ends a process whose main thread never
gets to run its handler, within the deadline; a SCHED_FIFO process that overloads a core
steps down to normal scheduling. Real child processes; nothing but them is signalled."""
import os
import signal
import subprocess
import sys
import textwrap

import pytest

CHILD = textwrap.dedent('''
    import os, signal, sys, time
    from flexarm_nodes.runtime.realtime import is_fifo, set_fifo_priority
    from flexarm_nodes.runtime.stop_guard import StopGuard
    mode = sys.argv[1]
    signal.signal(signal.SIGTERM, lambda *_: None)   # a flag the main loop never checks
    stepped = []
    guard = StopGuard(lambda s: None, stepped.append, deadline_s=0.5, window_s=0.1,
                      max_duty=0.8, overload_windows=2).start()
    fifo = set_fifo_priority(10) is None
    guard.raise_priority()
    print('ready', fifo, flush=True)
    end = time.monotonic() + 20
    while time.monotonic() < end:          # a main thread that never looks at any flag
        if mode == 'duty' and stepped:
            print('stepped', is_fifo(), stepped[0], flush=True)
            sys.exit(0)
''')


def _child(mode):
    return subprocess.Popen([sys.executable, '-c', CHILD, mode], stdout=subprocess.PIPE,
                            text=True)


def test_sigterm_ends_a_busy_process_within_the_deadline():
    p = _child('busy')
    try:
        assert p.stdout.readline().startswith('ready')
        p.send_signal(signal.SIGTERM)
        assert p.wait(timeout=10) == 128 + signal.SIGTERM
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()


def test_a_fifo_process_that_overloads_a_core_steps_down():
    if not hasattr(os, 'sched_setscheduler'):
        pytest.skip('no SCHED_FIFO on this platform')
    p = _child('duty')
    try:
        ready = p.stdout.readline().split()
        if ready[1] != 'True':
            pytest.skip('SCHED_FIFO not permitted here (needs CAP_SYS_NICE)')
        line = p.stdout.readline().split(maxsplit=2)
        assert line[:2] == ['stepped', 'False'] and 'SCHED_FIFO dropped' in line[2]
        assert p.wait(timeout=10) == 0
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
