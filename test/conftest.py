"""Test harness: an exclusive ROS_DOMAIN_ID per test process, process and shm cleanup.

- The domain id is taken at import (before anything initialises rclpy) and exported, so
  every child inherits it and parallel runs never see each other.
- `procs` starts real node processes and stops every one of them at teardown, also when the
  test fails (their logs are printed then).
- Fast DDS shared-memory segments created by this run and left unused are removed at the end.
- SIGTERM to the test process is turned into KeyboardInterrupt, so fixtures still stop their
  children; children also get SIGTERM from the kernel if the test process dies outright
  (runtime/launcher.py, PR_SET_PDEATHSIG).
"""
from __future__ import annotations

import importlib.util
import os
import signal
from pathlib import Path

import pytest

from flexarm_nodes.runtime import shm
from flexarm_nodes.runtime.domain import acquire_domain_id
from flexarm_nodes.runtime.env import apply_ros_defaults
from flexarm_nodes.runtime.launcher import ProcessGroup

pytest_plugins = ['pytester']

apply_ros_defaults()
os.environ['ROS_DOMAIN_ID'] = str(acquire_domain_id())
_SHM_BEFORE = shm.snapshot()


def _terminated(signum, frame):
    raise KeyboardInterrupt(f'signal {signum}')


if signal.getsignal(signal.SIGTERM) in (signal.SIG_DFL, None):
    signal.signal(signal.SIGTERM, _terminated)


def pytest_configure(config):
    spec = importlib.util.spec_from_file_location('flexarm_test_isolation',
                                                  Path(__file__).with_name('isolation.py'))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    config.pluginmanager.register(module, 'flexarm-isolation')


def pytest_sessionfinish(session, exitstatus):
    shm.cleanup(_SHM_BEFORE)


@pytest.hookimpl(tryfirst=True, hookwrapper=True)
def pytest_runtest_makereport(item, call):
    outcome = yield
    rep = outcome.get_result()
    setattr(item, f'rep_{rep.when}', rep)


@pytest.fixture
def procs(request, tmp_path):
    """A ProcessGroup whose children are all stopped at teardown (logs shown on failure)."""
    group = ProcessGroup(log_dir=tmp_path / 'logs')
    try:
        yield group
    finally:
        group.stop()
        rep = getattr(request.node, 'rep_call', None)
        if rep is not None and rep.failed:
            for child in group.children:
                text = group.log_text(child.name)
                print(f'----- {child.name} (exit {child.proc.returncode}) -----\n{text[-4000:]}')
        shm.cleanup(_SHM_BEFORE)


@pytest.fixture
def ros_context():
    """An rclpy context for the test process itself; shut down at teardown."""
    import rclpy

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    try:
        yield ctx
    finally:
        if ctx.ok():
            rclpy.shutdown(context=ctx)
