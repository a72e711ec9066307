"""flexarm across two hosts: two network namespaces joined by a veth pair, made by the test.

Host A (10.213.7.1/30) runs plant_sim (tudora3, lockstep); host B (10.213.7.2/30) runs
velocity_controller, mpc_planner and `flexarm goal --wait`. Each side keeps flexarm's default
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and names the other in ``ROS_STATIC_PEERS``, as
docs/multihost.md tells users to do on two machines.

Two namespaces on one machine still share /dev/shm, and in LOCALHOST mode rmw_fastrtps adds
Fast DDS's shared-memory transport itself (neither ``FASTDDS_BUILTIN_TRANSPORTS=UDPv4`` nor a
profile can remove it there). So plant_sim gets a private /dev/shm (a tmpfs in its own mount
namespace), as a second machine would have: whatever reaches the plant has crossed the veth.

The namespaces hold only ``lo`` and their veth end (IPv6 off), their routing tables only the
/30 and loopback, so nothing can leave them; a packet capture on the veth checks that every
frame went between the two addresses, and the veth counters that it carried the traffic.
Namespaces and veth get names unique to the run and are deleted at teardown, also on failure.
"""
from __future__ import annotations

import ctypes
import ipaddress
import json
import os
import secrets
import select
import shutil
import socket
import subprocess
import sys
import threading
from collections import Counter
from dataclasses import dataclass

import pytest

from flexarm_nodes.runtime.launcher import node_argv
from flexarm_nodes.runtime.peers import dds_ports, host_settings

pytestmark = pytest.mark.ros

SUBNET = ipaddress.ip_network('10.213.7.0/30')
ADDR_A, ADDR_B = '10.213.7.1', '10.213.7.2'
LOOPBACK = ipaddress.ip_network('127.0.0.0/8')
OUTSIDE = '192.0.2.1'           # TEST-NET-1: only asked of the routing table, never sent to
CLONE_NEWNET = 0x40000000
ETH_P_ALL, ETH_P_IP, ETH_P_ARP = 0x0003, 0x0800, 0x0806
Q0 = [0.0, -0.3, 0.4]
GOAL = ['0.3', '-0.5', '0.6']


@dataclass(frozen=True)
class Host:
    """One namespace: its name, its veth end and that end's address."""

    netns: str
    dev: str
    addr: str

    def run(self, *argv: str) -> list[str]:
        """argv that runs `argv` inside this namespace."""
        return ['ip', 'netns', 'exec', self.netns, *argv]


def _ip(*args: str) -> str:
    out = subprocess.run(['ip', *args], capture_output=True, text=True, timeout=30)
    if out.returncode != 0:
        raise RuntimeError(f'ip {" ".join(args)}: {out.stderr.strip()}')
    return out.stdout


def _skip_reason() -> str | None:
    if not sys.platform.startswith('linux'):
        return 'network namespaces need Linux'
    if os.geteuid() != 0:
        return 'creating network namespaces needs root'
    missing = [t for t in ('ip', 'unshare', 'mount', 'sysctl') if shutil.which(t) is None]
    if missing:
        return f'{", ".join(missing)} not installed (iproute2, util-linux, procps)'
    probe = f'fxprobe{os.getpid()}{secrets.token_hex(2)}'
    try:
        _ip('netns', 'add', probe)
    except (RuntimeError, OSError, subprocess.TimeoutExpired) as err:
        return f'ip netns is unavailable here: {err}'
    _ip('netns', 'del', probe)
    return None


def _make_pair(a: Host, b: Host) -> None:
    for h in (a, b):
        _ip('netns', 'add', h.netns)
        # no IPv6 on the new interfaces: no link-local chatter besides the test's own traffic
        subprocess.run(h.run('sysctl', '-qw', 'net.ipv6.conf.all.disable_ipv6=1',
                             'net.ipv6.conf.default.disable_ipv6=1'), check=True, timeout=30)
    # both ends are created inside the namespaces: the host's interfaces are never touched
    _ip('link', 'add', a.dev, 'netns', a.netns, 'type', 'veth', 'peer', 'name', b.dev,
        'netns', b.netns)
    for h in (a, b):
        _ip('-n', h.netns, 'addr', 'add', f'{h.addr}/{SUBNET.prefixlen}', 'dev', h.dev)
        _ip('-n', h.netns, 'link', 'set', 'lo', 'up')
        _ip('-n', h.netns, 'link', 'set', h.dev, 'up')


@pytest.fixture
def hosts():
    """Hosts A and B joined by a veth pair; both namespaces are deleted at teardown."""
    reason = _skip_reason()
    if reason:
        pytest.skip(reason)
    tag = f'{os.getpid()}{secrets.token_hex(2)}'      # ≤ 11 characters: names ≤ 15
    a = Host(f'fxa{tag}', f'fxa{tag}', ADDR_A)
    b = Host(f'fxb{tag}', f'fxb{tag}', ADDR_B)
    try:
        _make_pair(a, b)
        yield a, b
    finally:
        for h in (a, b):   # deleting a namespace deletes its veth end, and so the pair
            subprocess.run(['ip', 'netns', 'del', h.netns], capture_output=True, timeout=30)


def veth_packets(h: Host) -> tuple[int, int]:
    """(rx, tx) packet counters of the host's veth end."""
    stats = json.loads(_ip('-n', h.netns, '-s', '-j', 'link', 'show', h.dev))[0]['stats64']
    return stats['rx']['packets'], stats['tx']['packets']


def routes(h: Host) -> list[str]:
    """Destinations of every IPv4 route in every table of the namespace."""
    return [r['dst'] for r in json.loads(_ip('-n', h.netns, '-j', '-4', 'route', 'show',
                                             'table', 'all'))]


def _inside(dst: str) -> bool:
    if dst == 'default':
        return False
    net = ipaddress.ip_network(dst, strict=False)
    return net.subnet_of(SUBNET) or net.subnet_of(LOOPBACK)


class VethCapture:
    """Every frame on a host's veth end (both directions), tallied by a thread that joins the
    host's network namespace (setns affects that thread only)."""

    def __init__(self, h: Host) -> None:
        self.host = h
        self.ipv4: Counter[tuple[str, str, int]] = Counter()   # (src, dst, protocol)
        self.arp: Counter[tuple[str, str]] = Counter()
        self.other: Counter[int] = Counter()                     # other ethertypes
        self.udp_ports: Counter[int] = Counter()    # destination ports (first fragments)
        self._stop = threading.Event()
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name='veth-capture', daemon=True)

    def __enter__(self) -> VethCapture:
        self._thread.start()
        if not self._ready.wait(30) or self._error:
            raise RuntimeError(f'packet capture on {self.host.dev} did not start: '
                               f'{self._error}')
        return self

    def __exit__(self, *exc) -> None:
        self._stop.set()
        self._thread.join(30)

    def _run(self) -> None:
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            with open(f'/run/netns/{self.host.netns}') as ns:
                if libc.setns(ns.fileno(), CLONE_NEWNET) != 0:
                    raise OSError(ctypes.get_errno(), 'setns')
            sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.htons(ETH_P_ALL))
            sock.bind((self.host.dev, 0))
            sock.setblocking(False)
        except BaseException as err:  # noqa: BLE001 - reported by __enter__
            self._error = err
            self._ready.set()
            return
        with sock:
            self._ready.set()
            while True:
                stopping = self._stop.is_set()
                while True:                     # drain what is queued
                    try:
                        self._tally(sock.recv(65536))
                    except BlockingIOError:
                        break
                if stopping:
                    return
                select.select([sock], [], [], 0.1)

    def _tally(self, frame: bytes) -> None:
        ethertype = int.from_bytes(frame[12:14], 'big')
        if ethertype == ETH_P_IP:
            proto = frame[23]
            self.ipv4[(socket.inet_ntoa(frame[26:30]), socket.inet_ntoa(frame[30:34]),
                       proto)] += 1
            udp = 14 + (frame[14] & 0x0F) * 4
            if proto == socket.IPPROTO_UDP and int.from_bytes(frame[20:22], 'big') & 0x1FFF == 0:
                self.udp_ports[int.from_bytes(frame[udp + 2:udp + 4], 'big')] += 1
        elif ethertype == ETH_P_ARP:
            self.arp[(socket.inet_ntoa(frame[28:32]), socket.inet_ntoa(frame[38:42]))] += 1
        else:
            self.other[ethertype] += 1

    def udp(self, src: str, dst: str) -> int:
        return self.ipv4[(src, dst, socket.IPPROTO_UDP)]


def peer_env(other: Host) -> dict[str, str]:
    """What `flexarm peers ADDR` tells a host to export to reach `other` (docs/multihost.md):
    LOCALHOST discovery, the other host as static peer, this run's domain id."""
    return host_settings(os.environ, [other.addr]).env()


def firewall_allows(port: int) -> bool:
    """True if `port` is one `flexarm peers` tells users to open for this run's domain."""
    ports = dds_ports(int(os.environ['ROS_DOMAIN_ID']))
    return any(lo <= port <= hi for lo, hi in (ports.flows, ports.span))


def private_shm(argv: list[str]) -> list[str]:
    """argv run with a /dev/shm of its own (a tmpfs in a private mount namespace)."""
    return ['unshare', '--mount', '--propagation', 'private', 'sh', '-c',
            'mount -t tmpfs -o size=64m,mode=1777 flexarm-shm /dev/shm && exec "$@"',
            'flexarm-private-shm', *argv]


def test_namespaces_reach_only_each_other(hosts):
    for h in hosts:
        assert all(_inside(dst) for dst in routes(h)), routes(h)
        out = subprocess.run(['ip', '-n', h.netns, 'route', 'get', OUTSIDE],
                             capture_output=True, text=True, timeout=30)
        assert out.returncode != 0 and 'unreachable' in out.stderr, out
        links = json.loads(_ip('-n', h.netns, '-j', 'link', 'show'))
        assert sorted(link['ifname'] for link in links) == sorted(['lo', h.dev])


def test_goal_is_reached_with_plant_and_cascade_on_two_hosts(hosts, procs):
    a, b = hosts
    before = veth_packets(a)
    with VethCapture(a) as cap:
        plant = procs.start('plant_sim', a.run(*private_shm(node_argv('plant_sim', params={
            'robot': 'tudora3', 'clock_mode': 'lockstep', 'initial_q': Q0,
            'marker_rate': 0.0, 'lockstep_inputs': ['motor_effort']}))), env=peer_env(b))
        procs.start('velocity_controller', b.run(*node_argv('velocity_controller', params={
            'robot': 'tudora3', 'lockstep': True, 'reference_period': 0.05})),
            env=peer_env(a))
        procs.start('mpc_planner', b.run(*node_argv('mpc_planner', params={'lockstep': True})),
                    env=peer_env(a))
        goal = procs.start('goal', b.run(sys.executable, '-m', 'flexarm_nodes.cli.main', 'goal',
                                         *GOAL, '--wait', '--timeout', '120',
                                         '--discovery-timeout', '120'), env=peer_env(a))
        code = goal.proc.wait(timeout=300)
        with open(f'/proc/{plant.proc.pid}/mountinfo') as f:
            plant_shm = [ln for ln in f if ' /dev/shm ' in ln]
        procs.stop()
    assert code == 0, procs.log_text('goal')
    assert 'goal reached' in procs.log_text('goal')
    # the plant had a /dev/shm of its own: no shared-memory path to host B
    assert plant_shm and 'flexarm-shm' in plant_shm[-1], plant_shm
    # DDS crossed the veth, both ways, and every frame on it went between the two addresses
    assert cap.udp(a.addr, b.addr) > 0 and cap.udp(b.addr, a.addr) > 0, cap.ipv4
    assert {(s, d) for s, d, _ in cap.ipv4} <= {(a.addr, b.addr), (b.addr, a.addr)}, cap.ipv4
    assert set(cap.arp) <= {(a.addr, b.addr), (b.addr, a.addr)}, cap.arp
    assert not cap.other, cap.other
    # and only to the UDP ports docs/multihost.md (`flexarm peers`) says a firewall must pass
    assert all(firewall_allows(p) for p in cap.udp_ports), sorted(cap.udp_ports)
    after = veth_packets(a)
    assert after[0] > before[0] and after[1] > before[1], (before, after)
