"""Scenario files: the shipped ones parse; malformed ones give one line naming the field."""
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.paths import shipped_robots
from flexarm_nodes.scenarios.events import due, timeline
from flexarm_nodes.scenarios.schema import load_scenario, shipped_scenarios


@pytest.mark.parametrize('robot', shipped_robots())
def test_every_robot_ships_a_plant_only_scenario(robot):
    sc = load_scenario(f'{robot}_plant_only')
    assert sc.robot == robot and sc.nodes[0].node == 'plant_sim'
    params = sc.node_params(sc.nodes[0])
    assert params['robot'] == robot and params['clock_mode'] == 'realtime'
    assert all(isinstance(x, float) for x in params.get('initial_q', []))


def test_shipped_scenarios_all_parse():
    for name in shipped_scenarios():
        load_scenario(name)


BASE = """
robot: piezo_link
duration: 2.0
nodes:
  - node: plant_sim
    params: {clock_mode: freerun}
"""


def write(tmp_path, text):
    p = tmp_path / 'sc.yaml'
    p.write_text(text)
    return str(p)


def test_minimal_file_defaults(tmp_path):
    sc = load_scenario(write(tmp_path, BASE))
    assert sc.name == 'sc' and sc.namespace == '/flexarm' and sc.goals == ()
    assert sc.node_params(sc.nodes[0]) == {'robot': 'piezo_link', 'clock_mode': 'freerun'}


@pytest.mark.parametrize('extra, needle', [
    ('speed: 3\n', 'speed'),
    ('namespace: flexarm\n', 'namespace'),
    ('goals:\n  - {at: -1.0, q: [1.0]}\n', 'goals[0].at'),
    ('disturbances:\n  - {at: 1.0, link: link, force: [1.0]}\n', 'disturbances[0].force'),
])
def test_bad_fields_are_named(tmp_path, extra, needle):
    pattern = needle.replace('[', '.').replace(']', '.')
    with pytest.raises(ConfigError, match=rf'sc\.yaml: .*{pattern}'):
        load_scenario(write(tmp_path, BASE + extra))


def test_bad_node_entries(tmp_path):
    with pytest.raises(ConfigError, match='nodes.0..params.rate'):
        load_scenario(write(tmp_path, BASE.replace('{clock_mode: freerun}', '{rate: .nan}')))
    with pytest.raises(ConfigError, match='unique'):
        load_scenario(write(tmp_path, BASE + '  - node: plant_sim\n'))
    with pytest.raises(ConfigError, match='missing field duration'):
        load_scenario(write(tmp_path, BASE.replace('duration: 2.0\n', '')))
    with pytest.raises(ConfigError, match='not found'):
        load_scenario('no_such_scenario')


def test_timeline_orders_goals_and_disturbances(tmp_path):
    sc = load_scenario(write(tmp_path, BASE + 'goals:\n  - {at: 2.0, q: [1.0]}\n'
                             'disturbances:\n  - {at: 0.5, link: link}\n'))
    events = timeline(sc)
    assert [e.at for e in events] == [0.5, 2.0]
    now, rest = due(events, 1.0)
    assert [e.at for e in now] == [0.5] and [e.at for e in rest] == [2.0]
