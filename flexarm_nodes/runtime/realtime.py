"""Real-time scheduling of a node process (the `thread_priority` parameter).

Like ros2_control's controller_manager, a node may ask for SCHED_FIFO at a priority 1–99 so
that its callbacks are not preempted by ordinary processes. Here it applies to every thread
of the process (the executor thread and the DDS receive threads it depends on); threads
created later inherit it. Linux only; it needs CAP_SYS_NICE or an `rtprio` limit
(/etc/security/limits.conf) — without them the process keeps normal scheduling and the
caller gets the reason, never an exception. The kernel's RT throttling (95 % by default)
keeps a runaway FIFO thread from locking a core.
"""
from __future__ import annotations

import os
from pathlib import Path

MAX_PRIORITY = 99


def thread_ids(pid: int | str = 'self') -> list[int]:
    """Thread ids of process `pid`."""
    return sorted(int(t) for t in os.listdir(Path('/proc') / str(pid) / 'task'))


def set_fifo_priority(priority: int, pid: int | str = 'self') -> str | None:
    """SCHED_FIFO at `priority` for every thread of `pid` (0: leave scheduling alone).

    Returns None on success (or for 0), else the reason it could not be applied.
    """
    if not isinstance(priority, int) or isinstance(priority, bool) or \
            not 0 <= priority <= MAX_PRIORITY:
        raise ValueError(f'thread_priority = {priority!r} out of range [0, {MAX_PRIORITY}]')
    if priority == 0:
        return None
    if not hasattr(os, 'sched_setscheduler'):
        return 'SCHED_FIFO is not available on this platform'
    try:
        tids = thread_ids(pid)
    except OSError as err:
        return f'cannot list the threads of process {pid}: {err.strerror}'
    for tid in tids:
        try:
            os.sched_setscheduler(tid, os.SCHED_FIFO, os.sched_param(priority))
        except ProcessLookupError:
            continue      # the thread ended meanwhile
        except PermissionError:
            return ('not permitted to use SCHED_FIFO (needs CAP_SYS_NICE or an rtprio limit '
                    f'>= {priority}); running with normal scheduling')
    return None


def set_normal_scheduling(pid: int | str = 'self') -> None:
    """SCHED_OTHER for every thread of `pid` (the step-down from SCHED_FIFO); never raises."""
    if not hasattr(os, 'sched_setscheduler'):
        return
    try:
        tids = thread_ids(pid)
    except OSError:
        return
    for tid in tids:
        try:
            os.sched_setscheduler(tid, os.SCHED_OTHER, os.sched_param(0))
        except OSError:
            continue


def is_fifo(pid: int | str = 'self') -> bool:
    """True if the main thread of `pid` runs SCHED_FIFO."""
    try:
        return os.sched_getscheduler(0 if pid == 'self' else int(pid)) == os.SCHED_FIFO
    except (OSError, AttributeError):
        return False
