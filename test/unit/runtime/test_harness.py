"""The test harness itself: exclusive domain ids, children stopped when a test fails, when the
test process is terminated, or when it is killed outright; stale shm segments removed."""
from __future__ import annotations

import os
import select
import signal
import subprocess
import sys
from pathlib import Path

from flexarm_nodes.runtime import shm

HARNESS = Path(__file__).resolve().parents[2]
SLEEPER = [sys.executable, '-c', 'import time\nwhile True: time.sleep(1)']


def wait_gone(pid: int, timeout: float) -> bool:
    """Block until process `pid` has exited (pidfd, no polling) or the timeout passes."""
    try:
        fd = os.pidfd_open(pid)
    except ProcessLookupError:
        return True
    try:
        ready, _, _ = select.select([fd], [], [], timeout)
        return bool(ready)
    finally:
        os.close(fd)


def test_domain_id_is_exported_and_held_exclusively():
    did = int(os.environ['ROS_DOMAIN_ID'])
    code = ('import fcntl, os, sys\n'
            f'fd = os.open("{os.environ.get("FLEXARM_DOMAIN_LOCK_DIR", "/tmp/flexarm-domains")}'
            f'/{did}.lock", os.O_RDWR)\n'
            'try:\n    fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)\nexcept OSError:\n'
            '    sys.exit(3)\n')
    assert subprocess.run([sys.executable, '-c', code], timeout=30).returncode == 3
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def _harness(pytester) -> None:
    """The suite's conftest and its isolation plugin in a pytester directory."""
    pytester.makeconftest((HARNESS / 'conftest.py').read_text())
    (pytester.path / 'isolation.py').write_text((HARNESS / 'isolation.py').read_text())


def test_children_are_stopped_when_a_test_fails(pytester):
    _harness(pytester)
    pidfile = pytester.path / 'pid'
    pytester.makepyfile(f'''
def test_fails(procs):
    child = procs.start('sleeper', {SLEEPER!r})
    open({str(pidfile)!r}, 'w').write(str(child.proc.pid))
    assert False, 'on purpose'
''')
    result = pytester.runpytest_subprocess('-p', 'no:cacheprovider', timeout=120)
    result.assert_outcomes(failed=1)
    assert wait_gone(int(pidfile.read_text()), 10)


def _parent_with_child(tmp_path: Path, body: str) -> tuple[subprocess.Popen, int]:
    """A python parent that starts a sleeper via ProcessGroup, prints its pid, then `body`."""
    script = tmp_path / 'parent.py'
    script.write_text(
        'import sys\nfrom flexarm_nodes.runtime.launcher import ProcessGroup\n'
        f'g = ProcessGroup()\nc = g.start("sleeper", {SLEEPER!r})\n'
        'print(c.proc.pid, flush=True)\n' + body)
    parent = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                              stdin=subprocess.PIPE, text=True)
    pid = int(parent.stdout.readline())
    return parent, pid


def test_children_die_with_a_killed_parent(tmp_path):
    parent, pid = _parent_with_child(tmp_path, 'sys.stdin.read()\n')
    try:
        os.kill(pid, 0)  # alive while the parent lives (raises if not)
        parent.send_signal(signal.SIGKILL)
        parent.wait(timeout=10)
        assert wait_gone(pid, 10)
    finally:
        if parent.poll() is None:
            parent.kill()


def test_fixture_teardown_runs_on_sigterm(pytester):
    _harness(pytester)
    pidfile = pytester.path / 'pid'
    pytester.makepyfile(f'''
import os, signal

def test_terminated(procs):
    child = procs.start('sleeper', {SLEEPER!r})
    open({str(pidfile)!r}, 'w').write(str(child.proc.pid))
    os.kill(os.getpid(), signal.SIGTERM)
''')
    pytester.runpytest_subprocess('-p', 'no:cacheprovider', timeout=120)
    assert wait_gone(int(pidfile.read_text()), 10)


def test_a_hung_dds_test_fails_with_its_stack_and_the_run_goes_on(pytester):
    _harness(pytester)
    pytester.makepyfile('''
import select
import pytest

@pytest.mark.forked
@pytest.mark.deadline(10)
def test_hangs(ros_context):
    select.select([], [], [])   # blocks for ever

@pytest.mark.forked
def test_after(ros_context):
    assert ros_context.ok()
''')
    result = pytester.runpytest_subprocess('-p', 'no:cacheprovider', timeout=120)
    result.assert_outcomes(failed=1, passed=1)
    result.stdout.fnmatch_lines(['*call did not finish within 10 s*', '*in test_hangs*'])


def test_a_teardown_hang_after_a_passed_call_keeps_the_result_and_is_reported(pytester):
    _harness(pytester)
    pytester.makepyfile('''
import select
import pytest

@pytest.fixture
def stuck_teardown(ros_context):
    yield
    select.select([], [], [])

@pytest.mark.forked
def test_passes(stuck_teardown):
    assert True
''')
    result = pytester.runpytest_subprocess('-p', 'no:cacheprovider', '-o',
                                           'flexarm_teardown_grace_s=2', timeout=120)
    result.assert_outcomes(passed=1)
    result.stdout.fnmatch_lines(['*teardown hangs*', '*test_passes: teardown exceeded 2 s*'])


def test_shm_cleanup_removes_only_new_unused_segments(tmp_path, monkeypatch):
    monkeypatch.setattr(shm, 'SHM', tmp_path)
    (tmp_path / 'fastrtps_old').write_bytes(b'x')
    before = shm.snapshot()
    (tmp_path / 'fastrtps_new').write_bytes(b'x')
    (tmp_path / 'fastrtps_busy').write_bytes(b'x')
    (tmp_path / 'other_file').write_bytes(b'x')
    monkeypatch.setattr(shm, '_in_use', lambda: {'fastrtps_busy'})
    assert shm.cleanup(before) == ['fastrtps_new']
    assert sorted(p.name for p in tmp_path.iterdir()) == ['fastrtps_busy', 'fastrtps_old',
                                                          'other_file']


def test_a_failing_dds_test_under_faulthandler_timeout_fails_and_the_run_goes_on(pytester):
    # a forked child once blocked for ever cancelling the parent's faulthandler watchdog
    _harness(pytester)
    pytester.makepyfile('''
import pytest

@pytest.mark.forked
def test_fails(ros_context):
    assert False, 'on purpose'

@pytest.mark.forked
def test_after(ros_context):
    assert ros_context.ok()
''')
    result = pytester.runpytest_subprocess('-p', 'no:cacheprovider', '-o',
                                           'faulthandler_timeout=600', timeout=120)
    result.assert_outcomes(failed=1, passed=1)


def test_a_forked_test_after_an_in_process_dds_test_runs_in_the_process(pytester):
    # the fork would copy the earlier test's Fast DDS threads' locks: rclpy.init blocked
    _harness(pytester)
    pytester.makepyfile('''
import pytest

def test_in_process(ros_context):
    import rclpy
    node = rclpy.create_node('in_process', context=ros_context)
    node.destroy_node()

@pytest.mark.forked
@pytest.mark.deadline(60)
def test_forked_after(ros_context):
    assert ros_context.ok()
''')
    result = pytester.runpytest_subprocess('-p', 'no:cacheprovider', timeout=120)
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(['*not forked*', '*test_forked_after*'])
