"""A node's command line checked before (and while) rclpy reads it: one-line reasons.

rcl parses ``--ros-args`` inside ``rclpy.init``; a missing or malformed ``--params-file``, a
trailing ``-p`` or an unknown ROS flag then surfaces as an RCLError traceback with exit code 1
(and rcl's own ``[ERROR] … Failed to parse global arguments`` line). The node runner
(runtime/node_main.py) calls :func:`check_ros_args` first and :func:`init_rclpy` instead of
``rclpy.init``; either returns the reason as one line, which the runner prints as
``prog: reason`` with exit code 2 (bad input), before any node exists. Nothing here imports
rclpy at module level.

Checked before rclpy: arguments outside ``--ros-args … [--]`` (flexarm's node executables
take none; ``inner_cascade`` strips its own ``--nodes`` first), and every ``--params-file``:
it exists, is a readable file, is valid YAML, and its top level maps node names to
``ros__parameters`` (rcl's params file format). Everything else rcl rejects (bad remap or
``-p`` rule, mixed-type lists, unknown flags, a value before ``ros__parameters``) comes back
from :func:`init_rclpy` as rcl's message without its source locations.
"""
from __future__ import annotations

import os
import re
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

import yaml

PARAMS_FILE = '--params-file'
_RCL_LOCATION = re.compile(r',? at /[^,]*:\d+')


def ros_blocks(argv: Sequence[str]) -> tuple[list[str], list[str]]:
    """(arguments inside ``--ros-args … [--]`` blocks, the others after argv[0])."""
    ros: list[str] = []
    other: list[str] = []
    inside = False
    for arg in list(argv)[1:]:
        if arg == '--ros-args':
            inside = True
        elif inside and arg == '--':
            inside = False
        elif inside:
            ros.append(arg)
        else:
            other.append(arg)
    return ros, other


def check_ros_args(argv: Sequence[str]) -> str | None:
    """Why the command line `argv` (argv[0] = program) is not acceptable, or None.

    Checks the non-ROS arguments (there must be none) and each ``--params-file`` (see the
    module docstring). Never raises for a bad argument; reads the params files.
    """
    ros, other = ros_blocks(argv)
    if other:
        return (f'unrecognized arguments: {" ".join(other)} (node options go after '
                f'--ros-args, e.g. --ros-args -p name:=value)')
    for i, arg in enumerate(ros):
        if arg != PARAMS_FILE:
            continue
        if i + 1 >= len(ros):
            return f'{PARAMS_FILE} needs a file name'
        why = params_file_reason(ros[i + 1])
        if why:
            return f'{PARAMS_FILE} {ros[i + 1]}: {why}'
    return None


def params_file_reason(path: str) -> str | None:
    """Why `path` is not a usable ROS params file, or None (see the module docstring)."""
    p = Path(path)
    if not p.exists():
        return 'no such file'
    if not p.is_file():
        return 'not a file'
    try:
        text = p.read_text()
    except (OSError, UnicodeDecodeError) as err:
        return f'cannot read it ({err.__class__.__name__}: {err})'.splitlines()[0]
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, 'problem_mark', None)
        where = f' at line {mark.line + 1}' if mark is not None else ''
        problem = getattr(err, 'problem', None) or str(err).splitlines()[0]
        return f'not valid YAML{where}: {problem}'
    expected = 'node names mapping to {ros__parameters: {name: value, ...}}'
    if data is None:
        return f'empty; expected {expected}'
    if not isinstance(data, dict):
        return f'top level is a {type(data).__name__}; expected {expected}'
    for key, value in data.items():
        if not isinstance(value, dict):
            return f'{key!r}: expected a mapping holding ros__parameters, got {value!r}'
    return None


def rcl_reason(err: Exception) -> str:
    """rcl's message of a failed ``rclpy.init`` as one line without C source locations."""
    name = type(err).__name__
    text = ' '.join(str(err).split())
    if name == 'UnknownROSArgsError':   # its text is the Python list of the arguments
        return f'unknown ROS arguments: {text.strip("[]").replace(chr(39), "")}'
    text = text.removeprefix('failed to initialize rcl: ')
    return _RCL_LOCATION.sub('', text).strip() or name


def init_rclpy(args: Sequence[str]) -> str | None:
    """``rclpy.init(args=args)`` (signal handlers left to the caller); returns None, or the
    one-line reason when rcl refuses the arguments (rcl's own error log is swallowed)."""
    import rclpy
    from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
    from rclpy.signals import SignalHandlerOptions

    with _StderrCapture() as captured:
        try:
            rclpy.init(args=list(args), signal_handler_options=SignalHandlerOptions.NO)
        except (_rclpy.RCLError, _rclpy.UnknownROSArgsError) as err:
            return rcl_reason(err)
    captured.replay()
    return None


class _StderrCapture:
    """File descriptor 2 redirected to a temporary file while inside the `with` block (rcl
    logs from C, past sys.stderr); `replay()` writes what was caught to the real stderr."""

    def __enter__(self) -> _StderrCapture:
        sys.stderr.flush()
        self.tmp = tempfile.TemporaryFile()
        self.saved = os.dup(2)
        os.dup2(self.tmp.fileno(), 2)
        return self

    def __exit__(self, *exc) -> None:
        sys.stderr.flush()
        os.dup2(self.saved, 2)
        os.close(self.saved)
        self.tmp.seek(0)
        self.text = self.tmp.read()
        self.tmp.close()

    def replay(self) -> None:
        if self.text:
            os.write(2, self.text)
