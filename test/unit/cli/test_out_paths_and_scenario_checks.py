"""`identify --out` never writes into the bag or into a folder, and `bringup` refuses an unknown
node module or robot before it starts anything (the end-to-end rows are in
test/integration/test_bad_input.py)."""
from __future__ import annotations

import dataclasses

import pytest

from flexarm_nodes.cli.cmd_bringup import check_scenario
from flexarm_nodes.cli.cmd_identify import out_file_reason
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.scenarios.schema import load_scenario


@pytest.fixture
def bag(tmp_path):
    d = tmp_path / 'run'
    d.mkdir()
    (d / 'metadata.yaml').write_text('rosbag2_bagfile_information: {}\n')
    (d / 'run_0.mcap').write_bytes(b'')
    return d


@pytest.mark.parametrize('out, words', [
    ('.', 'is a directory'),
    ('nowhere/modes.yaml', 'does not exist'),
    ('run/metadata.yaml', 'never overwritten'),
    ('run/run_0.mcap', 'never overwritten'),
])
def test_identify_out_is_refused(bag, out, words):
    why = out_file_reason(str(bag.parent / out), str(bag))
    assert why is not None and words in why


def test_identify_out_next_to_the_bag_files_is_fine(bag):
    assert out_file_reason(str(bag / 'modes.yaml'), str(bag)) is None
    assert out_file_reason(str(bag.parent / 'modes.yaml'), str(bag)) is None


def test_shipped_scenario_passes_the_checks():
    check_scenario(load_scenario('tudora3_plant_only'))


def test_unknown_node_module_is_refused():
    sc = load_scenario('tudora3_plant_only')
    entry = dataclasses.replace(sc.nodes[0], node='warp_core')
    with pytest.raises(ConfigError, match="node 'warp_core': no module"):
        check_scenario(dataclasses.replace(sc, nodes=(entry,)))


def test_unknown_robot_in_a_node_entry_is_refused():
    sc = load_scenario('tudora3_plant_only')
    entry = dataclasses.replace(sc.nodes[0], params={**sc.nodes[0].params, 'robot': 'nosuch'})
    with pytest.raises(ConfigError, match="robot 'nosuch' not found"):
        check_scenario(dataclasses.replace(sc, nodes=(entry,)))
