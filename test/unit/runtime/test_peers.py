"""Discovery settings for several hosts: peers, ranges, domain ids and the firewall ports."""
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.runtime.peers import dds_ports, host_settings, parse_domain, parse_peers


def test_peers_are_separated_by_semicolons():
    assert parse_peers('10.0.0.2; arm-b.lab ;;') == ('10.0.0.2', 'arm-b.lab')
    assert parse_peers('') == ()


@pytest.mark.parametrize('text, reason', [
    ('10.0.0.2,10.0.0.3', 'separate peers with ";", not ","'),
    ('10.0.0.2:7410', 'without a port'),
    ('fe80::1', 'IPv4 addresses only'),
    ('10.0.0.300', 'not an IPv4 address'),
    ('arm b', 'not an IPv4 address or a host name'),
    ('-arm', 'not an IPv4 address or a host name'),
])
def test_a_bad_peer_is_named(text, reason):
    with pytest.raises(ConfigError) as err:
        parse_peers(text)
    assert reason in str(err.value) and '\n' not in str(err.value)


def test_unset_range_is_flexarms_localhost_and_keeps_the_peers():
    s = host_settings({'ROS_STATIC_PEERS': '10.0.0.2'})
    assert (s.discovery_range, s.peers, s.domain_id) == ('LOCALHOST', ('10.0.0.2',), 0)
    assert s.env() == {'ROS_DOMAIN_ID': '0', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST',
                       'ROS_STATIC_PEERS': '10.0.0.2'}


def test_given_peers_and_domain_replace_the_environment():
    s = host_settings({'ROS_STATIC_PEERS': '10.0.0.9', 'ROS_DOMAIN_ID': '3'},
                      ['10.0.0.2', '10.0.0.3'], 7)
    assert s.env()['ROS_STATIC_PEERS'] == '10.0.0.2;10.0.0.3' and s.domain_id == 7


@pytest.mark.parametrize('env, reason', [
    ({'ROS_LOCALHOST_ONLY': '1', 'ROS_STATIC_PEERS': '10.0.0.2'}, 'ROS_LOCALHOST_ONLY=1'),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'OFF', 'ROS_STATIC_PEERS': '10.0.0.2'},
     'static peers are used only with LOCALHOST or SUBNET'),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT', 'ROS_STATIC_PEERS': '10.0.0.2'},
     'static peers are used only'),
    ({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'localhost'}, "expected one of LOCALHOST, SUBNET"),
    ({'ROS_DOMAIN_ID': '233'}, 'expected an integer in [0, 232]'),
    ({'ROS_DOMAIN_ID': 'seven'}, 'expected an integer in [0, 232]'),
])
def test_settings_that_would_not_work_are_refused(env, reason):
    with pytest.raises(ConfigError) as err:
        host_settings(env)
    assert reason in str(err.value)


def test_range_off_without_peers_is_fine():
    assert host_settings({'ROS_AUTOMATIC_DISCOVERY_RANGE': 'OFF'}).peers == ()


def test_empty_domain_id_is_zero():
    assert parse_domain('') == 0 and parse_domain(' 42 ') == 42


def test_ports_follow_the_rtps_mapping():
    # domain 0, participant 0: discovery 7410, user 7411 (the well-known ROS 2 ports)
    p = dds_ports(0, participants=1)
    assert (p.discovery, p.user) == ((7410, 7410), (7411, 7411))
    p = dds_ports(7)
    assert p.discovery == (9160, 9222) and p.user == (9161, 9223) and p.span == (9160, 9223)
    assert p.flows == (7000, 7399)
    assert dds_ports(232).span[1] < 65536
