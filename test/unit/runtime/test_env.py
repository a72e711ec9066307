"""ROS environment defaults and domain-id allocation."""
import sys

from flexarm_nodes.runtime import domain
from flexarm_nodes.runtime.env import apply_ros_defaults, child_env


def test_localhost_discovery_is_the_default():
    env = apply_ros_defaults({})
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'


def test_user_setting_is_kept():
    env = apply_ros_defaults({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET'})
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'


def test_ament_prefix_path_gets_the_interpreter_prefix_once():
    env = apply_ros_defaults({'AMENT_PREFIX_PATH': '/opt/other'})
    parts = env['AMENT_PREFIX_PATH'].split(':')
    assert parts == ['/opt/other', sys.prefix]
    assert apply_ros_defaults(env)['AMENT_PREFIX_PATH'].split(':') == parts


def test_child_env_carries_extras():
    env = child_env({'ROS_DOMAIN_ID': '42'})
    assert env['ROS_DOMAIN_ID'] == '42'
    assert 'ROS_AUTOMATIC_DISCOVERY_RANGE' in env


def test_domain_ids_are_exclusive(tmp_path, monkeypatch):
    monkeypatch.setattr(domain, 'LOCK_DIR', tmp_path)
    a = domain.acquire_domain_id()
    b = domain.acquire_domain_id()
    assert a != b and domain.FIRST <= a <= domain.LAST
    domain.release_domain_id(a)
    domain.release_domain_id(b)


def test_node_argv_keeps_strings_strings():
    from flexarm_nodes.runtime.launcher import node_argv

    argv = node_argv('vibration_damping', params={'law': 'off', 'gain': 1.5, 'lockstep': True,
                                                  'inputs': ['motor_effort', 'pzt_voltage'],
                                                  'name': "it's"})
    text = ' '.join(argv)
    assert "law:='off'" in text and 'gain:=1.5' in text and 'lockstep:=true' in text
    assert "inputs:=['motor_effort','pzt_voltage']" in text and "name:='it''s'" in text
