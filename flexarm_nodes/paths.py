"""Where flexarm's shipped data (config/robots, config/scenarios, config/params) lives.

Order: $FLEXARM_CONFIG_DIR, the source checkout (editable install), the installed share folder
(colcon / ament: share/flexarm/config, found through ament_index or sys.prefix).
"""
from __future__ import annotations

import os
import sys
from pathlib import Path


def config_dir() -> Path:
    """The config/ folder flexarm reads shipped robots and scenarios from."""
    env = os.environ.get('FLEXARM_CONFIG_DIR')
    if env:
        return Path(env)
    source = Path(__file__).resolve().parent.parent / 'config'
    if (source / 'robots').is_dir():
        return source
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory('flexarm')) / 'config'
        if share.is_dir():
            return share
    except Exception:  # ament_index not importable or package not indexed
        pass
    return Path(sys.prefix) / 'share' / 'flexarm' / 'config'


def robot_file(name_or_path: str) -> Path:
    """Path of a robot YAML: an existing file path, or a shipped robot's name."""
    p = Path(name_or_path)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        return p
    return config_dir() / 'robots' / f'{name_or_path}.yaml'


def shipped_robots() -> list[str]:
    """Names of the robots in config/robots."""
    return sorted(p.stem for p in (config_dir() / 'robots').glob('*.yaml'))
