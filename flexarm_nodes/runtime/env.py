"""ROS environment defaults applied by every flexarm entry point.

- ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless the user set it: no DDS traffic leaves
  loopback, except to the hosts the user names in ``ROS_STATIC_PEERS`` (docs/multihost.md).
- ``AMENT_PREFIX_PATH`` includes the interpreter prefix, so ament_index finds the message
  definitions of a pip-installed ROS (needed for bag schemas) and flexarm's own share folder.
- ``FASTRTPS_DEFAULT_PROFILES_FILE`` (and Fast DDS 3's ``FASTDDS_DEFAULT_PROFILES_FILE``) =
  config/fastdds/writer_timing.xml, unless the user set either variable (even empty)
  or has a ``DEFAULT_FASTRTPS_PROFILES.xml`` in the working directory: reliable writers
  heartbeat every 50 ms instead of Fast DDS's 3 s, which otherwise leaves a burst of
  acknowledgement work every 3 s that makes 500 Hz control cycles late (docs/cascade.md).
"""
from __future__ import annotations

import os
import sys
from collections.abc import MutableMapping
from pathlib import Path

FASTDDS_PROFILE_VARS = ('FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')
FASTDDS_CWD_PROFILE = 'DEFAULT_FASTRTPS_PROFILES.xml'   # Fast DDS reads it when no variable is


def apply_ros_defaults(env: MutableMapping[str, str] | None = None) -> MutableMapping[str, str]:
    """Set flexarm's ROS defaults in `env` (default: os.environ) without overriding the user."""
    env = os.environ if env is None else env
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    prefix = sys.prefix
    parts = [p for p in env.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    if prefix not in parts:
        parts.append(prefix)
        env['AMENT_PREFIX_PATH'] = os.pathsep.join(parts)
    if not any(v in env for v in FASTDDS_PROFILE_VARS) and \
            not Path(FASTDDS_CWD_PROFILE).is_file():
        profile = fastdds_profile()
        if profile.is_file():
            for var in FASTDDS_PROFILE_VARS:
                env[var] = str(profile)
    return env


def fastdds_profile() -> Path:
    """flexarm's Fast DDS profile file (writer timing; module docstring)."""
    from flexarm_nodes.paths import config_dir

    return config_dir() / 'fastdds' / 'writer_timing.xml'


def child_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    """Environment for a child ROS process: the parent's, with flexarm's defaults and `extra`.

    Children must be started with ``sys.executable`` (the venv's python): the ROS wheels'
    bootstrap re-executes with LD_LIBRARY_PATH set, and a child that inherits the bootstrap
    marker without that variable cannot import rclpy (docs/architecture.md, Layers: processes).
    """
    env = dict(os.environ)
    apply_ros_defaults(env)
    # small dense algebra per step: BLAS threads only add contention between the graph's
    # processes (measured: 2× CPU for no gain in plant_sim); the user may override
    env.setdefault('OPENBLAS_NUM_THREADS', '1')
    if extra:
        env.update(extra)
    return env
