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
