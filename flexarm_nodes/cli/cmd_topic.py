"""`flexarm topic list|echo|hz [TOPIC]`: the graph's topics, for pip installs without ros2cli.

- list: every topic with its type(s) after `--wait` s of discovery;
- echo TOPIC: print each message as YAML (`-n N` messages, then exit; 0 = until Ctrl-C);
- hz TOPIC: receive rate once per second over the last `--window` messages (`--duration S`,
  0 = until Ctrl-C).

The subscription matches every publisher: best effort unless all publishers are reliable,
transient local when all are (latched topics print their last message). A topic that no
publisher offers within `--timeout` s exits 2.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from collections import deque

import yaml

from flexarm_nodes.errors import ConfigError

ACTIONS = ('list', 'echo', 'hz')


def register(sub) -> None:
    p = sub.add_parser('topic', help='list topics, echo messages, measure rates',
                       description=__doc__.splitlines()[0])
    p.add_argument('action', choices=ACTIONS, metavar='ACTION', help='list | echo | hz')
    p.add_argument('topic', nargs='?', default='', metavar='TOPIC',
                   help='topic name, e.g. /flexarm/joint_states')
    p.add_argument('-n', '--count', type=int, default=0, metavar='N',
                   help='echo: exit after N messages (default 0 = until Ctrl-C)')
    p.add_argument('--window', type=int, default=100, metavar='N',
                   help='hz: messages the rate is averaged over (default 100)')
    p.add_argument('--duration', type=float, default=0.0, metavar='S',
                   help='hz/echo: exit after S s (default 0 = until Ctrl-C or --count)')
    p.add_argument('--timeout', type=float, default=5.0, metavar='S',
                   help='wait up to S s for a publisher of TOPIC (default 5)')
    p.add_argument('--wait', type=float, default=1.0, metavar='S',
                   help='list: discovery time (default 1 s)')
    p.set_defaults(func=run)


def _check(args: argparse.Namespace) -> None:
    for flag, v, lo in (('--timeout', args.timeout, 0.0), ('--wait', args.wait, 0.0),
                        ('--duration', args.duration, -1.0)):
        if not (math.isfinite(v) and v > lo) and not (flag == '--duration' and v == 0):
            raise ConfigError(f'{flag} {v}: must be a finite number of seconds > 0')
    if args.count < 0:
        raise ConfigError(f'--count {args.count}: must be >= 0')
    if args.window < 2:
        raise ConfigError(f'--window {args.window}: must be >= 2')
    if args.action == 'list' and args.topic:
        raise ConfigError(f'topic list: unexpected TOPIC {args.topic!r}')
    if args.action != 'list' and not args.topic:
        raise ConfigError(f'topic {args.action}: TOPIC missing')


def to_plain(msg):
    """A message as plain Python (dicts, lists, numbers, strings) for YAML output."""
    if hasattr(msg, 'get_fields_and_field_types'):
        return {f: to_plain(getattr(msg, f)) for f in msg.get_fields_and_field_types()}
    if isinstance(msg, bytes | bytearray):
        return list(msg)
    if isinstance(msg, list | tuple) or type(msg).__name__ in ('ndarray', 'array'):
        return [to_plain(v) for v in msg]
    if hasattr(msg, 'item'):  # numpy scalars
        return msg.item()
    return msg


class RateWindow:
    """Receive rate over the last `window` arrival times (s): (rate Hz, min, max, std dev
    of the intervals) or None with fewer than two arrivals."""

    def __init__(self, window: int) -> None:
        self.times: deque[float] = deque(maxlen=window)

    def add(self, t: float) -> None:
        self.times.append(t)

    def stats(self) -> tuple[float, float, float, float] | None:
        if len(self.times) < 2:
            return None
        ts = list(self.times)
        d = [b - a for a, b in zip(ts, ts[1:])]
        mean = sum(d) / len(d)
        std = math.sqrt(sum((x - mean) ** 2 for x in d) / len(d))
        return (1.0 / mean if mean > 0 else math.inf, min(d), max(d), std)


def _qos(node, name: str):
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

    infos = node.get_publishers_info_by_topic(name)
    reliable = bool(infos) and all(
        i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
    latched = bool(infos) and all(
        i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos)
    return QoSProfile(depth=100,
                      reliability=ReliabilityPolicy.RELIABLE if reliable
                      else ReliabilityPolicy.BEST_EFFORT,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


def run(args: argparse.Namespace) -> int:
    _check(args)
    from flexarm_nodes.cli.ros_client import cli_node, topic_name

    name = topic_name(args.topic) if args.topic else ''
    with cli_node('topic') as (node, spin_until):
        if args.action == 'list':
            spin_until(lambda: False, args.wait)
            for topic, types in sorted(node.get_topic_names_and_types()):
                print(f'{topic} [{", ".join(types)}]')
            return 0
        types: list[str] = []

        def found() -> bool:
            types[:] = [t for n, ts in node.get_topic_names_and_types() if n == name
                        for t in ts]
            return bool(types) and bool(node.get_publishers_info_by_topic(name))
        if not spin_until(found, args.timeout):
            raise ConfigError(f'{name}: no publisher within {args.timeout:g} s')
        from flexarm_nodes.nodes.bag_qos import message_class

        try:
            cls = message_class(types[0])
        except (ImportError, AttributeError, ValueError):
            raise ConfigError(f'{name}: type {types[0]} is not installed here') from None
        end = time.monotonic() + args.duration if args.duration > 0 else math.inf
        if args.action == 'echo':
            got = [0]

            def on_msg(msg) -> None:
                got[0] += 1
                sys.stdout.write(yaml.safe_dump(to_plain(msg), sort_keys=False) + '---\n')
                sys.stdout.flush()
            node.create_subscription(cls, name, on_msg, _qos(node, name))
            spin_until(lambda: (args.count and got[0] >= args.count)
                       or time.monotonic() >= end, math.inf if end == math.inf else
                       args.duration)
            return 0
        window = RateWindow(args.window)
        node.create_subscription(cls, name, lambda _m: window.add(time.monotonic()),
                                 _qos(node, name), raw=True)
        while time.monotonic() < end:
            spin_until(lambda: False, min(1.0, max(0.0, end - time.monotonic())))
            s = window.stats()
            if s is None:
                print(f'{name}: no messages yet')
            else:
                print(f'{name}: average rate {s[0]:.3f} Hz  min {s[1]:.4f} s  max {s[2]:.4f} s'
                      f'  std dev {s[3]:.5f} s  window {len(window.times)}')
            sys.stdout.flush()
        return 0
