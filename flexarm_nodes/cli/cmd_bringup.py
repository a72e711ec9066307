"""`flexarm bringup SCENARIO [--out DIR]`: start a scenario's nodes, stop them together.

Starts every node entry as its own process (runtime/launcher.py: venv python, flexarm's ROS
environment defaults, own session), sends the scenario's timed goals and disturbances, and
stops all of them after `duration` wall seconds, on Ctrl-C, or as soon as one exits on its
own. Exit code 0 when every node ran until stopped (or exited 0), 1 if a node failed, 2 for
a bad scenario file.
"""
from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

from flexarm_nodes.scenarios.events import due, timeline
from flexarm_nodes.scenarios.schema import load_scenario

POLL_S = 0.05
LATE_WARN_S = 5.0


def topic_name(key: str) -> str:
    from flexarm_msgs_py.topics import topic

    return topic(key).name


def register(sub) -> None:
    p = sub.add_parser('bringup', help='start the nodes of a scenario file',
                       description=__doc__.splitlines()[0])
    p.add_argument('scenario', metavar='SCENARIO',
                   help='scenario name in config/scenarios or a YAML path')
    p.add_argument('--out', metavar='DIR', help='write node logs to DIR/logs (default: a '
                   'temporary directory)')
    p.add_argument('--duration', type=float, metavar='S',
                   help="override the scenario's duration [s] (0 = until Ctrl-C)")
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    import tempfile

    from flexarm_nodes.errors import ConfigError
    from flexarm_nodes.runtime.launcher import ProcessGroup, node_argv

    sc = load_scenario(args.scenario)
    duration = sc.duration if args.duration is None else args.duration
    if not duration >= 0:
        raise ConfigError(f'--duration {args.duration}: must be >= 0 s')
    out = Path(args.out) if args.out else Path(tempfile.mkdtemp(prefix='flexarm-bringup-'))
    out.mkdir(parents=True, exist_ok=True)
    (out / 'scenario.yaml').write_text(sc.path.read_text())
    group = ProcessGroup(log_dir=out / 'logs')
    events = timeline(sc)
    sender = _Sender(sc) if events else None
    stop = {'now': False}
    previous = signal.signal(signal.SIGTERM, lambda *_: stop.update(now=True))
    code = 0
    try:
        for entry in sc.nodes:
            child = group.start(entry.name, node_argv(entry.node, sc.node_params(entry),
                                                      sc.namespace, entry.remaps))
            print(f'started {entry.name} (pid {child.proc.pid}), log {child.log}')
        t0 = time.monotonic()
        while not stop['now']:
            elapsed = time.monotonic() - t0
            if duration > 0 and elapsed >= duration:
                break
            ended = [c for c in group.children if c.proc.poll() is not None]
            if ended:
                c = ended[0]
                print(f'{c.name} exited with code {c.proc.returncode}', file=sys.stderr)
                code = 0 if c.proc.returncode == 0 else 1
                if code:
                    tail = group.log_text(c.name).strip().splitlines()[-1:]
                    if tail:
                        print(f'{c.name}: {tail[0]}', file=sys.stderr)
                break
            now_due, later = due(events, elapsed)
            # an event waits until its topic has a reader (nodes still starting up)
            events = [e for e in now_due if not sender.send(e.what, elapsed - e.at)] + later
            if sender is not None:
                sender.spin(POLL_S)
            else:
                time.sleep(POLL_S)
    except KeyboardInterrupt:
        pass
    finally:
        codes = group.stop()
        if sender is not None:
            sender.close()
        signal.signal(signal.SIGTERM, previous)
    print('stopped: ' + ', '.join(f'{k} ({v})' for k, v in codes.items()) + f'; logs in {out}')
    return code


class _Sender:
    """A small rclpy node in the bringup process publishing the scenario's goals and
    disturbances."""

    def __init__(self, sc) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        from flexarm_msgs_py.qos import topic_qos
        from flexarm_msgs_py.topics import topic

        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node('bringup', namespace=sc.namespace, context=self.ctx)
        self.pubs = {k: self.node.create_publisher(topic(k).msg_class(), topic(k).name,
                                                   topic_qos(k))
                     for k in ('goal', 'disturbance')}
        self.executor = EventsExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.warned: set[int] = set()

    def send(self, what, late: float) -> bool:
        """Publish a due event once its topic has a subscriber; False: try again later."""
        import numpy as np

        from flexarm_msgs_py import convert as cv
        from flexarm_msgs_py.values import Wrench
        from flexarm_nodes.scenarios.schema import TimedGoal

        key = 'goal' if isinstance(what, TimedGoal) else 'disturbance'
        pub = self.pubs[key]
        if pub.get_subscription_count() == 0:
            if late > LATE_WARN_S and id(what) not in self.warned:
                self.warned.add(id(what))
                print(f'{key} at {what.at:g} s still waiting for a subscriber on '
                      f'{topic_name(key)}', file=sys.stderr)
            return False
        if key == 'goal':
            pub.publish(cv.make_joint_state([], 0, position=list(what.q)))
            print(f'goal {list(what.q)} sent ({late:.2f} s late)')
        else:
            pub.publish(cv.make_wrench(Wrench(what.link, np.array(what.force),
                                              np.array(what.torque))))
            print(f'disturbance on {what.link} sent ({late:.2f} s late)')
        return True

    def spin(self, timeout: float) -> None:
        self.executor.spin_once(timeout_sec=timeout)

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        if self.ctx.ok():
            import rclpy

            rclpy.shutdown(context=self.ctx)
