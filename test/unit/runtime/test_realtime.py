"""SCHED_FIFO for every thread of a process, or the reason it cannot be had."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest

from flexarm_nodes.runtime.realtime import set_fifo_priority, thread_ids

THREADS = ('import sys, threading\n'
           'ts = [threading.Thread(target=sys.stdin.read, daemon=True) for _ in range(2)]\n'
           '[t.start() for t in ts]\nprint("up", flush=True)\nsys.stdin.read()\n')


@pytest.mark.parametrize('bad', [-1, 100, 1.5, True, '50'])
def test_priority_out_of_range_names_the_value_and_range(bad):
    with pytest.raises(ValueError, match=r'thread_priority = .* out of range \[0, 99\]'):
        set_fifo_priority(bad)


def test_zero_leaves_scheduling_alone():
    before = os.sched_getscheduler(0)
    assert set_fifo_priority(0) is None
    assert os.sched_getscheduler(0) == before


def test_every_thread_of_the_process_gets_fifo_or_the_reason_is_returned():
    child = subprocess.Popen([sys.executable, '-c', THREADS], stdin=subprocess.PIPE,
                             stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == 'up'
        tids = thread_ids(child.pid)
        assert len(tids) >= 3
        reason = set_fifo_priority(1, child.pid)
        if reason is not None:       # no CAP_SYS_NICE here: refused with the reason
            assert 'not permitted' in reason and 'normal scheduling' in reason
        else:
            assert all(os.sched_getscheduler(t) == os.SCHED_FIFO for t in tids)
            assert all(os.sched_getparam(t).sched_priority == 1 for t in tids)
    finally:
        child.kill()
        child.wait(timeout=30)
