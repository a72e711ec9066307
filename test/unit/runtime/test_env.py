"""ROS environment defaults and domain-id allocation."""
import os
import subprocess
import sys
from xml.etree import ElementTree

import pytest

from flexarm_nodes.runtime import domain
from flexarm_nodes.runtime.env import (
    FASTDDS_CWD_PROFILE,
    FASTDDS_PROFILE_VARS,
    apply_ros_defaults,
    child_env,
    fastdds_profile,
)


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


def test_flexarm_fastdds_profile_is_the_default(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    env = apply_ros_defaults({})
    profile = fastdds_profile()
    assert env['FASTRTPS_DEFAULT_PROFILES_FILE'] == str(profile)
    assert env['FASTDDS_DEFAULT_PROFILES_FILE'] == str(profile)
    root = ElementTree.parse(profile).getroot()
    ns = {'p': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}
    writer = root.find('p:data_writer', ns)
    assert writer.get('is_default_profile') == 'true'
    period = writer.find('p:times/p:heartbeatPeriod', ns)
    assert int(period.find('p:sec', ns).text) == 0
    assert int(period.find('p:nanosec', ns).text) == 50_000_000


@pytest.mark.parametrize('var', ['FASTRTPS_DEFAULT_PROFILES_FILE',
                                 'FASTDDS_DEFAULT_PROFILES_FILE'])
def test_a_users_fastdds_profile_is_kept(var, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for value in ('/etc/my_profile.xml', ''):       # empty: the user wants none
        env = apply_ros_defaults({var: value})
        assert env[var] == value
        assert len([v for v in FASTDDS_PROFILE_VARS if v in env]) == 1


def test_a_profile_file_in_the_working_directory_is_left_to_fast_dds(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / FASTDDS_CWD_PROFILE).write_text('<profiles/>')
    env = apply_ros_defaults({})
    assert not any(v in env for v in FASTDDS_PROFILE_VARS)


@pytest.mark.ros
def test_fast_dds_loads_the_profile_without_an_error(tmp_path):
    """A real rclpy process with the profile: Fast DDS parses it (it logs XMLPARSER errors
    for a file it cannot read or parse, and carries on with its defaults)."""
    env = child_env({'ROS_DOMAIN_ID': os.environ.get('ROS_DOMAIN_ID', '0')})
    env.pop('FASTDDS_DEFAULT_PROFILES_FILE')
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(fastdds_profile())
    code = ('import rclpy; rclpy.init(); n = rclpy.create_node("profile_check"); '
            'n.create_publisher(__import__("std_msgs.msg").msg.Empty, "/profile_check", 10); '
            'print("created")')
    out = subprocess.run([sys.executable, '-c', code], env=env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=60)
    log = out.stdout + out.stderr                # Fast DDS logs to stdout
    assert out.returncode == 0 and 'created' in out.stdout, log
    assert 'XMLPARSER' not in log and 'Error' not in log, log
    bad = tmp_path / 'bad.xml'
    bad.write_text('<profiles')
    env['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(bad)
    out = subprocess.run([sys.executable, '-c', code], env=env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=60)
    assert 'XMLPARSER' in out.stdout + out.stderr   # the check above would see a broken one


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
