"""Every entry point defaults ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST before rclpy starts
(and keeps a user's own setting)."""
from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

SETUP = Path(__file__).resolve().parents[3] / 'setup.py'


def console_scripts() -> list[tuple[str, str]]:
    """(script, module) pairs from setup.py whose module exists."""
    text = SETUP.read_text()
    pairs = re.findall(r"'(\w+)': 'flexarm_nodes\.nodes\.(\w+):main'", text)
    out = []
    for script, mod in pairs:
        try:
            importlib.import_module(f'flexarm_nodes.nodes.{mod}')
        except ModuleNotFoundError:
            continue
        out.append((script, mod))
    return out


class _Seen(Exception):
    pass


def _spy(monkeypatch):
    import rclpy

    seen = {}

    def fake_init(*args, **kwargs):
        import os

        seen['range'] = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')
        raise _Seen

    monkeypatch.setattr(rclpy, 'init', fake_init)
    return seen


@pytest.mark.parametrize('script, module', console_scripts())
def test_node_entry_point_defaults_localhost(monkeypatch, script, module):
    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE', raising=False)
    seen = _spy(monkeypatch)
    mod = importlib.import_module(f'flexarm_nodes.nodes.{module}')
    with pytest.raises(_Seen):
        mod.main([script])
    assert seen['range'] == 'LOCALHOST'


def test_node_entry_point_keeps_the_users_setting(monkeypatch):
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET')
    seen = _spy(monkeypatch)
    from flexarm_nodes.nodes import plant_sim

    with pytest.raises(_Seen):
        plant_sim.main(['plant_sim'])
    assert seen['range'] == 'SUBNET'


def test_flexarm_cli_defaults_localhost(monkeypatch, capsys):
    import os

    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE', raising=False)
    from flexarm_nodes.cli.main import main

    assert main(['robots']) == 0
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def test_launched_children_get_localhost(monkeypatch):
    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE', raising=False)
    from flexarm_nodes.runtime.launcher import ProcessGroup

    assert ProcessGroup().env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def test_the_plant_node_is_among_the_checked_entry_points():
    assert ('plant_sim', 'plant_sim') in console_scripts()
