"""ROS environment defaults applied by every flexarm entry point.

- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless the user set it: no DDS traffic leaves
  loopback.
- ``AMENT_PREFIX_PATH`` includes the interpreter prefix, so ament_index finds the message
  definitions of a pip-installed ROS (needed for bag schemas) and flexarm's own share folder.
"""
from __future__ import annotations

import os
import sys
from collections.abc import MutableMapping


def apply_ros_defaults(env: MutableMapping[str, str] | None = None) -> MutableMapping[str, str]:
    """Set flexarm's ROS defaults in `env` (default: os.environ) without overriding the user."""
    env = os.environ if env is None else env
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    prefix = sys.prefix
    parts = [p for p in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    if prefix not in parts:
        parts.append(prefix)
        env['AMENT_PREFIX_PATH'] = os.pathsep.join(parts)
    return env


def child_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for a child ROS process: the parent's, with flexarm's defaults and `extra`.

    Children must be started with ``sys.executable`` (the venv's python): the ROS wheels'
    bootstrap re-executes with LD_LIBRARY_PATH set, and a child that inherits the bootstrap
    marker without that variable cannot import rclpy (DESIGN §8).
    """
    env = dict(os.environ)
    apply_ros_defaults(env)
    # small dense algebra per step: BLAS threads only add contention between the graph's
    # processes (measured: 2× CPU for no gain in plant_sim); the user may override
    env.setdefault('OPENBLAS_NUM_THREADS', '1')
    if extra:
        env.update(extra)
    return env
