"""Start and stop flexarm processes (the project's own process launcher).

Children run with the venv's python and the parent's environment plus flexarm's ROS defaults
(docs/architecture.md, Layers: processes). Each child gets its own session, so stopping it by
PID also reaches anything it spawned; only processes started here are ever signalled. On Linux
each child also asks the kernel for SIGTERM when its parent dies (PR_SET_PDEATHSIG), so a
launcher or test process that is killed outright (SIGKILL, OOM) leaves no orphaned nodes behind.
"""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

from flexarm_nodes.runtime.env import child_env

_PR_SET_PDEATHSIG = 1


def _load_prctl():
    """libc's prctl, resolved in the parent (the child only calls it: fork-safe)."""
    if not sys.platform.startswith('linux'):
        return None
    try:
        import ctypes

        return ctypes.CDLL(None, use_errno=True).prctl
    except (OSError, AttributeError):
        return None


_PRCTL = _load_prctl()


def _die_with_parent() -> None:
    """preexec_fn: SIGTERM this child when the thread that started it dies. (Start children
    from a long-lived thread, as flexarm's launchers and tests do.)"""
    _PRCTL(_PR_SET_PDEATHSIG, int(signal.SIGTERM), 0, 0, 0)


def node_argv(node: str, params: dict | None = None, namespace: str = '/flexarm',
              remaps: dict[str, str] | None = None, params_file: str | None = None,
              args: Sequence[str] = ()) -> list[str]:
    """argv that runs a flexarm node module with `args` and then --ros-args."""
    argv = [sys.executable, '-m', f'flexarm_nodes.nodes.{node}', *args, '--ros-args',
            '-r', f'__ns:={namespace}']
    for key, value in (params or {}).items():
        argv += ['-p', f'{key}:={_param_text(value)}']
    for a, b in (remaps or {}).items():
        argv += ['-r', f'{a}:={b}']
    if params_file:
        argv += ['--params-file', params_file]
    return argv


def composed_argv(nodes: dict[str, dict], params_file: str | os.PathLike,
                  shared: dict | None = None, namespace: str = '/flexarm') -> list[str]:
    """argv of one inner_cascade process hosting `nodes` ({node name: its parameters}).

    The parameters go to `params_file` (written here), keyed by each node's fully qualified
    name as ROS params files are; `shared` ones go under `/**` and reach every node that
    declares them. (`-p node:name:=v` on the command line only addresses nodes in the root
    namespace, so it cannot do this.)
    """
    import yaml

    ns = namespace.rstrip('/')
    doc = {f'{ns}/{name}': {'ros__parameters': dict(own)} for name, own in nodes.items()}
    if shared:
        doc['/**'] = {'ros__parameters': dict(shared)}
    path = Path(params_file)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return node_argv('inner_cascade', namespace=namespace, params_file=str(path),
                     args=('--nodes', ','.join(nodes)))


def _param_text(value) -> str:
    """A parameter value as ROS parses `-p name:=<text>` (YAML): strings are single-quoted so
    that e.g. 'off' or '1.0' stay strings instead of becoming a bool or a float."""
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return "'" + value.replace("'", "''") + "'"
    if isinstance(value, (list, tuple)):
        return '[' + ','.join(_param_text(v) for v in value) + ']'
    return str(value)


@dataclass
class Child:
    name: str
    proc: subprocess.Popen
    log: Path | None = None
    argv: list[str] = field(default_factory=list)


class ProcessGroup:
    """A set of child processes stopped together (context manager)."""

    def __init__(self, env_extra: dict[str, str] | None = None,
                 log_dir: str | os.PathLike | None = None) -> None:
        self.env = child_env(env_extra)
        self.log_dir = Path(log_dir) if log_dir else None
        self.children: list[Child] = []

    def start(self, name: str, argv: Sequence[str], env: dict[str, str] | None = None,
              capture: bool = True) -> Child:
        """Start one child; its stdout+stderr go to <log_dir>/<name>.log (or DEVNULL)."""
        log = None
        out = subprocess.DEVNULL
        if self.log_dir is not None and capture:
            self.log_dir.mkdir(parents=True, exist_ok=True)
            log = self.log_dir / f'{name}.log'
            out = open(log, 'wb')  # noqa: SIM115 - closed when the child is reaped
        proc = subprocess.Popen(list(argv), env={**self.env, **(env or {})}, stdout=out,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True,
                                preexec_fn=_die_with_parent if _PRCTL is not None else None)
        if out is not subprocess.DEVNULL:
            out.close()
        child = Child(name, proc, log, list(argv))
        self.children.append(child)
        return child

    def start_node(self, name: str, node: str, **kwargs) -> Child:
        return self.start(name, node_argv(node, **kwargs))

    def alive(self) -> list[str]:
        return [c.name for c in self.children if c.proc.poll() is None]

    def stop(self, grace_s: float = 5.0) -> dict[str, int]:
        """SIGINT, then SIGTERM, then SIGKILL after `grace_s` each; returns exit codes."""
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            running = [c for c in self.children if c.proc.poll() is None]
            if not running:
                break
            for c in running:
                try:
                    os.killpg(c.proc.pid, sig)
                except ProcessLookupError:
                    pass
            deadline = time.monotonic() + grace_s
            for c in running:
                try:
                    c.proc.wait(timeout=max(0.0, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    pass
        return {c.name: c.proc.returncode for c in self.children}

    def log_text(self, name: str) -> str:
        for c in self.children:
            if c.name == name and c.log and c.log.exists():
                return c.log.read_text(errors='replace')
        return ''

    def __enter__(self) -> ProcessGroup:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()
