"""The shipped Foxglove layout is the generated one and names only wire-contract topics."""
from __future__ import annotations

import json
import re
from pathlib import Path

from flexarm_msgs_py.topics import TOPICS
from flexarm_nodes.view.layout import layout_json

SHIPPED = Path(__file__).resolve().parents[3] / 'config' / 'foxglove' / 'flexarm.json'


def _strings(node):
    if isinstance(node, dict):
        for key, value in node.items():
            yield key
            yield from _strings(value)
    elif isinstance(node, list):
        for value in node:
            yield from _strings(value)
    elif isinstance(node, str):
        yield node


def test_shipped_layout_is_the_generated_one():
    assert SHIPPED.read_text() == layout_json(), \
        'regenerate: python -c "from flexarm_nodes.view.layout import layout_json; ' \
        'print(layout_json(), end=\'\')" > config/foxglove/flexarm.json'


def test_every_topic_in_the_layout_is_a_contract_topic_in_the_namespace():
    names = {f'/flexarm/{s.name}' for s in TOPICS.values() if not s.name.startswith('/')}
    used = {re.split(r'[.\[]', s, maxsplit=1)[0] for s in _strings(json.loads(layout_json()))
            if s.startswith('/flexarm/')}
    assert used and used <= names
    assert {'/flexarm/joint_states', '/flexarm/status', '/flexarm/robot_description'} <= used


def test_a_second_arm_gets_its_own_namespace():
    text = layout_json('/arm2', joints=1)
    assert '/arm2/joint_states.position[0]' in text and '/flexarm/' not in text
    assert '/arm2/joint_states.position[1]' not in text
