"""`flexarm peers [PEER ...] [--domain D]`: the discovery settings of this host, checked.

Prints what this host exports to join a flexarm graph on other hosts (docs/multihost.md) as
shell lines, ``eval "$(flexarm peers 192.168.10.2)"``, followed by the UDP ports a firewall
between the hosts must pass, as comments. Without PEER it reports and checks the present
environment. Exit code 0, or 2 with a one-line reason when the settings would not work (a
bad peer, ``,`` between peers, ROS_LOCALHOST_ONLY=1, a range in which peers are ignored, a
domain id out of range). ROS-free: nothing is resolved or sent.
"""
from __future__ import annotations

import argparse
import os
import shlex


def register(sub) -> None:
    p = sub.add_parser('peers', help='discovery settings for a graph on several hosts',
                       description=__doc__.splitlines()[0])
    p.add_argument('peers', nargs='*', metavar='PEER',
                   help='IPv4 address or host name of another host of the graph')
    p.add_argument('--domain', type=int, metavar='D',
                   help='ROS_DOMAIN_ID (default: the present one, else 0)')
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    print(render(os.environ, args.peers or None, args.domain))
    return 0


def render(env, peers=None, domain_id=None) -> str:
    """The shell lines for this host (raises ConfigError, see module docstring)."""
    from flexarm_nodes.runtime.peers import dds_ports, host_settings

    s = host_settings(env, peers, domain_id)
    lines = [f'export {k}={shlex.quote(v)}' for k, v in s.env().items()]
    if not s.peers:
        lines.append('# no static peers: only processes on this host are discovered')
        return '\n'.join(lines)
    ports = dds_ports(s.domain_id)
    lines += [
        f'# firewall: pass UDP both ways between this host and {", ".join(s.peers)}, ports '
        f'{ports.flows[0]}-{ports.flows[1]} and {ports.span[0]}-{ports.span[1]} '
        f'(domain {s.domain_id}), IP fragments included',
        '# on the other hosts: the same ROS_DOMAIN_ID, and this host among their peers',
        '# DDS here is unauthenticated and unencrypted: keep these hosts on a trusted network',
    ]
    return '\n'.join(lines)
