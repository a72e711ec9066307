"""Discovery settings for a flexarm graph spread over several hosts (docs/multihost.md).

ROS 2 Jazzy reads two variables: ``ROS_AUTOMATIC_DISCOVERY_RANGE`` (flexarm's default
LOCALHOST: discover only the processes of this host) and ``ROS_STATIC_PEERS`` (hosts that are
asked directly as well, separated by ``;``). With rmw_fastrtps_cpp a peer is an IPv4 address
or a host name (its first IPv4 address is used), without a port: each peer is asked on the
ports of its first 32 processes. `host_settings` checks a combination before any node starts
and says in one line what would be ignored; `dds_ports` gives the UDP ports a firewall between
the hosts must pass (Fast DDS's default port mapping, RTPS 2.2 §9.6.1.1).
"""
from __future__ import annotations

import ipaddress
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from flexarm_nodes.errors import ConfigError

RANGES = ('LOCALHOST', 'SUBNET', 'OFF', 'SYSTEM_DEFAULT')
PEER_RANGES = ('LOCALHOST', 'SUBNET')     # the ranges in which rmw_fastrtps uses static peers
DOMAIN_MAX = 232                          # largest id whose ports stay below 65536
DOMAIN_LINUX_MAX = 101                    # above, ports reach Linux's ephemeral range
PORT_BASE, DOMAIN_GAIN, PARTICIPANT_GAIN = 7400, 250, 2
DISCOVERY_OFFSET, USER_OFFSET = 10, 11
PEER_PARTICIPANTS = 32                    # processes per host a static peer is asked on
FLOW_PORTS = (PORT_BASE - 400, PORT_BASE - 1)   # Fast DDS's readers with ports of their own
_HOSTNAME = re.compile(r'(?=.{1,253}$)[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?'
                       r'(?:\.[A-Za-z0-9](?:[A-Za-z0-9-]{0,61}[A-Za-z0-9])?)*\.?$')


@dataclass(frozen=True)
class HostSettings:
    """What one host exports before it starts flexarm processes."""

    discovery_range: str
    peers: tuple[str, ...]
    domain_id: int

    def env(self) -> dict[str, str]:
        return {'ROS_DOMAIN_ID': str(self.domain_id),
                'ROS_AUTOMATIC_DISCOVERY_RANGE': self.discovery_range,
                'ROS_STATIC_PEERS': ';'.join(self.peers)}


@dataclass(frozen=True)
class DdsPorts:
    """UDP ports of one domain: (first, last) of each range; every second port of the
    discovery and user ranges is used (discovery 7410 + 250·D + 2·p, user one above)."""

    domain_id: int
    discovery: tuple[int, int]
    user: tuple[int, int]
    flows: tuple[int, int] = FLOW_PORTS

    @property
    def span(self) -> tuple[int, int]:
        """The discovery and user ports together, as one range for a firewall rule."""
        return self.discovery[0], self.user[1]


def parse_peers(text: str) -> tuple[str, ...]:
    """The peers of a ``ROS_STATIC_PEERS`` value; ConfigError names the first bad entry."""
    if ',' in text:
        raise ConfigError(f'ROS_STATIC_PEERS={text!r}: separate peers with ";", not ","')
    peers = tuple(p.strip() for p in text.split(';') if p.strip())
    for peer in peers:
        check_peer(peer)
    return peers


def check_peer(peer: str) -> str:
    """`peer` if it is an IPv4 address or a host name; ConfigError otherwise."""
    try:
        addr = ipaddress.ip_address(peer)
    except ValueError:
        addr = None
    if addr is not None:
        if addr.version != 4:
            raise ConfigError(f'peer {peer!r}: rmw_fastrtps takes IPv4 addresses only')
        return peer
    if re.fullmatch(r'[0-9.]+', peer):
        raise ConfigError(f'peer {peer!r}: not an IPv4 address')
    if ':' in peer:
        raise ConfigError(f'peer {peer!r}: give the address without a port (each peer is '
                          f'asked on the ports of its first {PEER_PARTICIPANTS} processes)')
    if not _HOSTNAME.match(peer):
        raise ConfigError(f'peer {peer!r}: not an IPv4 address or a host name')
    return peer


def parse_domain(text: str) -> int:
    """A ROS_DOMAIN_ID value (empty = 0); ConfigError outside [0, 232]."""
    text = text.strip()
    if not text:
        return 0
    try:
        did = int(text)
    except ValueError:
        did = -1
    if not 0 <= did <= DOMAIN_MAX:
        raise ConfigError(f'ROS_DOMAIN_ID={text!r}: expected an integer in [0, {DOMAIN_MAX}]'
                          f' (0 to {DOMAIN_LINUX_MAX} on Linux)')
    return did


def host_settings(env: Mapping[str, str], peers: Sequence[str] | None = None,
                  domain_id: int | None = None) -> HostSettings:
    """Settings of this host: `env`'s values, with `peers` / `domain_id` in their place when
    given. Unset range = flexarm's LOCALHOST. ConfigError when peers would be ignored."""
    if env.get('ROS_LOCALHOST_ONLY', '') == '1':
        raise ConfigError('ROS_LOCALHOST_ONLY=1 makes ROS ignore ROS_STATIC_PEERS and the '
                          'discovery range; unset it')
    rng = env.get('ROS_AUTOMATIC_DISCOVERY_RANGE', '') or 'LOCALHOST'
    if rng not in RANGES:
        raise ConfigError(f'ROS_AUTOMATIC_DISCOVERY_RANGE={rng!r}: expected one of '
                          f'{", ".join(RANGES)}')
    if peers is None:
        found = parse_peers(env.get('ROS_STATIC_PEERS', ''))
    else:
        found = tuple(check_peer(p) for p in peers)
    if found and rng not in PEER_RANGES:
        raise ConfigError(f'ROS_AUTOMATIC_DISCOVERY_RANGE={rng}: static peers are used only '
                          f'with {" or ".join(PEER_RANGES)}')
    did = parse_domain(env.get('ROS_DOMAIN_ID', '')) if domain_id is None else \
        parse_domain(str(domain_id))
    return HostSettings(rng, found, did)


def dds_ports(domain_id: int, participants: int = PEER_PARTICIPANTS) -> DdsPorts:
    """Discovery and user unicast ports of `participants` processes per host in a domain."""
    base = PORT_BASE + DOMAIN_GAIN * domain_id
    last = PARTICIPANT_GAIN * (participants - 1)
    return DdsPorts(domain_id, (base + DISCOVERY_OFFSET, base + DISCOVERY_OFFSET + last),
                    (base + USER_OFFSET, base + USER_OFFSET + last))
