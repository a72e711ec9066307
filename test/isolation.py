"""Tests that run rclpy inside the test process may run in a forked child with a deadline.

rclpy and Fast DDS can deadlock in their own threads while a participant is destroyed as
peers come and go (ros2/rclpy#456, #944); a thread stuck on a futex cannot be interrupted
from Python, and one such hang (in the bag tests, whose in-process watcher talks to a
recorder and a player) once stopped the whole suite. Tests marked `forked`, and every test
that uses the bag tests' `status_watch`, run in a child forked before it initialises rclpy:

- the child runs setup, call and teardown and sends each report back as it is made;
- past the deadline (default 300 s, or `@pytest.mark.deadline(s)`) the parent has the child
  dump every thread's stack (faulthandler), kills it, and reports the phase that hung as
  failed with those stacks attached: a hang is a failure that names itself, never a stall;
- when the call has passed and only the test-side rclpy teardown hangs, the kill is reported
  in the terminal summary (with the stacks) and the test keeps its result: what it tested
  has passed, and the process exit frees what the teardown could not;
- the child leaves with os._exit, so nothing of it runs twice.

Not every DDS test is forked: probe-based tests that follow 500 Hz streams missed messages
in a forked child now and then (not understood; they are reliable in one process), so they
run in the test process, where any test over 600 s ends the run with every thread's stack
(`faulthandler_timeout`), and the probe is closed only after the node processes stopped.
The node processes a test starts are in their own sessions and die with their parent
(runtime/launcher.py), so killing the child ends them too.
Set FLEXARM_TEST_NO_FORK=1 to run everything in one process (e.g. under a debugger).
A test is not forked either when Fast DDS threads already run in the test process (an
earlier in-process test started them; they outlive rclpy.shutdown): the child would inherit
their locks held and block in rclpy.init. It then runs in the process, and the terminal
summary says so. (The suite's own order runs the forked bag tests first.)
"""
from __future__ import annotations

import faulthandler
import json
import os
import select
import signal
import tempfile
import time

import pytest
from _pytest.runner import call_and_report

DEFAULT_DEADLINE_S = 300.0
TEARDOWN_GRACE_S = 60.0
_teardown_hangs: list[tuple[str, str, float]] = []
_not_forked: list[str] = []


def pytest_addoption(parser):
    parser.addini('flexarm_teardown_grace_s', 'seconds a forked DDS test may spend in teardown '
                  'after its call has passed', default=str(TEARDOWN_GRACE_S))


def pytest_configure(config):
    config.addinivalue_line('markers', 'forked: run in a forked child with a deadline')
    config.addinivalue_line(
        'markers', 'deadline(seconds): wall-clock limit of a forked DDS test (default 300 s)')


def _isolated(item) -> bool:
    return (item.get_closest_marker('forked') is not None
            or 'status_watch' in getattr(item, 'fixturenames', ())) and \
        not os.environ.get('FLEXARM_TEST_NO_FORK')


def dds_threads_running() -> bool:
    """True if a Fast DDS thread (named dds.*) lives in this process."""
    for tid in os.listdir('/proc/self/task'):
        try:
            with open(f'/proc/self/task/{tid}/comm') as f:
                if f.read().startswith('dds.'):
                    return True
        except OSError:
            continue        # the thread ended meanwhile
    return False


def _deadline(item) -> float:
    mark = item.get_closest_marker('deadline')
    return float(mark.args[0]) if mark and mark.args else DEFAULT_DEADLINE_S


def _grace(item) -> float:
    return float(item.config.getini('flexarm_teardown_grace_s'))


def _child(item, wfd: int, stack_path: str) -> None:
    """Run the three phases, writing each serialised report as one line; never returns."""
    code = 0
    try:
        with open(stack_path, 'w') as stacks:
            faulthandler.register(signal.SIGUSR1, file=stacks, all_threads=True)
            out = os.fdopen(wfd, 'w')
            hook = item.config.hook

            def send(report):
                out.write(json.dumps(hook.pytest_report_to_serializable(
                    config=item.config, report=report)) + '\n')
                out.flush()

            rep = call_and_report(item, 'setup', log=False)
            send(rep)
            if rep.passed and not item.config.getoption('setuponly', False):
                send(call_and_report(item, 'call', log=False))
            send(call_and_report(item, 'teardown', log=False, nextitem=None))
    except BaseException:  # noqa: BLE001 - the parent reports a missing phase
        code = 3
    os._exit(code)


def _read_reports(item, pid: int, rfd: int, deadline: float) -> tuple[list, bool]:
    """Reports from the child until it closes the pipe; (reports, timed_out)."""
    buf, reports = b'', []
    teardown_by = None
    while True:
        now = time.monotonic()
        limit = deadline if teardown_by is None else min(deadline, teardown_by)
        if now >= limit:
            return reports, True
        ready, _, _ = select.select([rfd], [], [], limit - now)
        if not ready:
            continue
        chunk = os.read(rfd, 65536)
        if not chunk:
            return reports, False
        buf += chunk
        while b'\n' in buf:
            line, buf = buf.split(b'\n', 1)
            rep = item.config.hook.pytest_report_from_serializable(
                config=item.config, data=json.loads(line))
            reports.append(rep)
            if rep.when == 'call' or (rep.when == 'setup' and not rep.passed):
                teardown_by = time.monotonic() + _grace(item)


def _kill(pid: int, stack_path: str) -> str:
    """Stacks of every thread of the hung child, then SIGKILL."""
    try:
        os.kill(pid, signal.SIGUSR1)
    except ProcessLookupError:
        pass
    end = time.monotonic() + 5.0
    text = ''
    while time.monotonic() < end:
        with open(stack_path) as fh:
            text = fh.read()
        if 'Current thread' in text or 'Thread 0x' in text:
            select.select([], [], [], 0.5)  # let it finish writing
            with open(stack_path) as fh:
                text = fh.read()
            break
        select.select([], [], [], 0.1)
    try:
        os.kill(pid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    os.waitpid(pid, 0)
    return text


def _hang_report(item, when: str, seconds: float, stacks: str):
    call = pytest.CallInfo.from_call(
        lambda: pytest.fail(f'{when} did not finish within {seconds:.0f} s; the child was '
                            f'killed. Stacks of its threads:\n{stacks}', pytrace=False), when)
    return pytest.TestReport.from_item_and_call(item, call)


@pytest.hookimpl(tryfirst=True)
def pytest_runtest_protocol(item, nextitem):
    if not _isolated(item):
        return None
    if dds_threads_running():
        _not_forked.append(item.nodeid)
        return None
    item.ihook.pytest_runtest_logstart(nodeid=item.nodeid, location=item.location)
    seconds = _deadline(item)
    fd, stack_path = tempfile.mkstemp(prefix='flexarm-stacks-', suffix='.txt')
    os.close(fd)
    # pytest's faulthandler_timeout watchdog is a thread: a fork would copy its lock held and
    # the child would block for ever cancelling it (pytest_exception_interact). Our deadline
    # replaces it for this test.
    faulthandler.cancel_dump_traceback_later()
    rfd, wfd = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(rfd)
        _child(item, wfd, stack_path)
    os.close(wfd)
    try:
        reports, timed_out = _read_reports(item, pid, rfd, time.monotonic() + seconds)
        if timed_out:
            stacks = _kill(pid, stack_path)
        else:
            os.waitpid(pid, 0)
    except BaseException:
        _kill(pid, stack_path)
        raise
    finally:
        os.close(rfd)
    phases = {r.when: r for r in reports}
    if timed_out and 'teardown' not in phases:
        call = phases.get('call')
        if call is not None and call.passed or 'setup' in phases and not phases['setup'].passed:
            _teardown_hangs.append((item.nodeid, stacks, _grace(item)))
            reports.append(pytest.TestReport(item.nodeid, item.location, {}, 'passed', None,
                                             'teardown', []))
        else:
            when = 'call' if 'setup' in phases else 'setup'
            reports.append(_hang_report(item, when, seconds, stacks))
    elif 'teardown' not in phases:
        reports.append(_hang_report(item, 'teardown' if phases else 'setup', 0.0,
                                    'the child exited without reporting'))
    os.unlink(stack_path)
    # the parent never set this item up; drop what the next item does not share
    item.session._setupstate.teardown_exact(nextitem)
    for rep in reports:
        item.ihook.pytest_runtest_logreport(report=rep)
    item.ihook.pytest_runtest_logfinish(nodeid=item.nodeid, location=item.location)
    return True


def pytest_terminal_summary(terminalreporter):
    tr = terminalreporter
    if _not_forked:
        tr.section('run in the test process, not forked (DDS threads of an earlier test live)')
        for nodeid in _not_forked:
            tr.write_line(nodeid)
    if not _teardown_hangs:
        return
    tr.section('test-side rclpy teardown hangs (child killed; test results kept)')
    for nodeid, stacks, grace in _teardown_hangs:
        tr.write_line(f'{nodeid}: teardown exceeded {grace:.0f} s')
        tr.write_line(stacks[-6000:])
