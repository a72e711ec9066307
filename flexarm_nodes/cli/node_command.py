"""Run a node in the CLI's own process (`flexarm record`, `flexarm view`): the node's main()
with parameter overrides built from the command line, the namespace and sim time applied."""
from __future__ import annotations

import sys
from collections.abc import Callable


def run_node_command(main: Callable, prog: str, namespace: str, use_sim_time: bool,
                     overrides: list) -> int:
    """`main(argv, overrides)` of a node module; returns its exit code."""
    argv = [prog, '--ros-args', '-r', f'__ns:={namespace}']
    if use_sim_time:
        argv += ['-p', 'use_sim_time:=true']
    code = main(argv, overrides)
    sys.stderr.flush()
    return code
