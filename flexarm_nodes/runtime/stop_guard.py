"""The stop guard: SIGINT/SIGTERM end a node within a bounded time, even when it is
overloaded at real-time priority, and a SCHED_FIFO process never starves the machine.

A node's Python signal handler runs only in its main thread, between bytecodes. A process
at SCHED_FIFO whose threads never yield (an overloaded 1 kHz loop, its own DDS threads at the
same priority) can starve that thread for tens of seconds, so a Ctrl-C seemed ignored and
the machine itself stalled. The guard does not depend on the main thread:

- Python's C-level signal handler writes the signal number to a wakeup fd
  (`signal.set_wakeup_fd`) in whatever thread the kernel picked. A guard thread, at the
  highest FIFO priority when the process uses FIFO, blocks on that fd: on the first
  SIGINT/SIGTERM it steps every thread of the process down to normal scheduling (so the main
  thread runs and the machine breathes), tells the runner, and arms a deadline: a process
  still alive `deadline_s` later exits at once (`os._exit`, code 128 + signal). A second
  signal exits at once.
- Duty cycle: every `window_s` it measures the process's CPU time per wall second. Under
  SCHED_FIFO, a process above `max_duty` of one core for `overload_windows` windows in a
  row steps down to normal scheduling and reports why (`on_step_down`): a real-time loop
  that cannot keep up is better run late than let starve everything else.

Only the process's own threads are touched; nothing here signals another process.
"""
from __future__ import annotations

import os
import select
import signal
import threading
import time
from collections.abc import Callable

from flexarm_nodes.runtime.realtime import MAX_PRIORITY, is_fifo, set_normal_scheduling

STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM)


class StopGuard:
    """Watches for stop signals and real-time overload (module docstring).

    on_stop(signum): called in the guard thread on the first stop signal (set a flag only).
    on_step_down(reason): called in the guard thread when FIFO scheduling is dropped.
    """

    def __init__(self, on_stop: Callable[[int], None],
                 on_step_down: Callable[[str], None] | None = None, *,
                 deadline_s: float = 3.0, window_s: float = 0.5, max_duty: float = 0.9,
                 overload_windows: int = 4) -> None:
        self.on_stop = on_stop
        self.on_step_down = on_step_down
        self.deadline_s = float(deadline_s)
        self.window_s = float(window_s)
        self.max_duty = float(max_duty)
        self.overload_windows = int(overload_windows)
        self.signum: int | None = None
        self.stepped_down = ''
        self._r = self._w = -1
        self._previous_fd = -1
        self._thread: threading.Thread | None = None
        self._closing = False

    # ------------------------------------------------------------ life
    def start(self) -> StopGuard:
        """Install the wakeup fd and start the guard thread (call from the main thread)."""
        self._r, self._w = os.pipe()
        os.set_blocking(self._w, False)
        self._previous_fd = signal.set_wakeup_fd(self._w, warn_on_full_buffer=False)
        self._thread = threading.Thread(target=self._run, name='flexarm-stop-guard',
                                        daemon=True)
        self._thread.start()
        return self

    def close(self) -> None:
        """Stop watching (the runner finished its teardown in time)."""
        self._closing = True
        try:
            signal.set_wakeup_fd(self._previous_fd)
        except (ValueError, OSError):
            pass
        for fd in (self._w, self._r):
            try:
                os.close(fd)
            except OSError:
                pass

    def raise_priority(self) -> None:
        """Put the guard thread above every other thread of a FIFO process (called after the
        process went FIFO; a refusal is harmless)."""
        if self._thread is None or self._thread.native_id is None:
            return
        try:
            os.sched_setscheduler(self._thread.native_id, os.SCHED_FIFO,
                                  os.sched_param(MAX_PRIORITY))
        except (OSError, AttributeError):
            pass

    # ------------------------------------------------------------ thread
    def _run(self) -> None:
        last_wall, last_cpu = time.monotonic(), time.process_time()
        hot = 0
        deadline = None
        while not self._closing:
            timeout = self.window_s if deadline is None else \
                max(0.0, min(self.window_s, deadline - time.monotonic()))
            try:
                ready, _, _ = select.select([self._r], [], [], timeout)
                data = os.read(self._r, 64) if ready else b''
            except (OSError, ValueError):
                return          # closed
            for signum in data:
                if signum not in STOP_SIGNALS:
                    continue
                if self.signum is not None:
                    os._exit(128 + signum)      # a second stop signal: now
                self.signum = signum
                set_normal_scheduling()
                deadline = time.monotonic() + self.deadline_s
                self.on_stop(signum)
            now = time.monotonic()
            if deadline is not None and now >= deadline and not self._closing:
                os._exit(128 + int(self.signum or signal.SIGTERM))
            if now - last_wall >= self.window_s:
                cpu = time.process_time()
                duty = (cpu - last_cpu) / (now - last_wall)
                last_wall, last_cpu = now, cpu
                hot = hot + 1 if duty > self.max_duty and is_fifo() else 0
                if hot >= self.overload_windows and not self.stepped_down:
                    set_normal_scheduling()
                    self.stepped_down = (f'SCHED_FIFO dropped: {duty:.0%} of a core for '
                                         f'{hot * self.window_s:g} s (overloaded)')
                    if self.on_step_down is not None:
                        self.on_step_down(self.stepped_down)
