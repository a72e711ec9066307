"""Run one scenario: start its nodes (and a recorder), send its goals and disturbances, stop.

Used by `flexarm bringup` and `flexarm demo`. Every node is its own process
(runtime/launcher.py). With ``record`` a recorder process writes the run to ``OUT/bag``
(sim-time log times when the plant publishes /clock). With ``until_reached`` the run ends
``settle`` wall seconds after the planner reports the last goal reached (mpc_planner status,
followed with planning/progress.GoalProgress as `flexarm goal` does), or fails after
``timeout`` wall seconds. rclpy is imported only when the scenario has goals, disturbances or
``until_reached``.
"""
from __future__ import annotations

import signal
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from flexarm_nodes.scenarios.events import due, timeline
from flexarm_nodes.scenarios.schema import NodeEntry, Scenario

POLL_S = 0.05
LATE_WARN_S = 5.0
GOAL_RESEND_S = 1.0  # a goal the planner has not acknowledged is sent again (same goal id)


@dataclass
class RunResult:
    """Outcome of one scenario run. code: 0 ok, 1 failed (node failure, goal not reached),
    2 a node refused its input (exited with code 2: bad parameter, robot or params file)."""

    code: int
    out: Path
    bag: Path | None = None
    reached: bool | None = None          # None: not waited for
    reason: str = ''
    interrupted: bool = False            # Ctrl-C / SIGTERM ended the run
    wall_s: float = 0.0
    exit_codes: dict[str, int] = field(default_factory=dict)


def recorder_entry(sc: Scenario, out: Path, bag_name: str = 'bag') -> NodeEntry:
    """A recorder writing OUT/<bag_name>, on sim time when the plant publishes /clock."""
    plant = next((e for e in sc.nodes if e.node == 'plant_sim'), None)
    sim_clock = plant is not None and plant.params.get('clock_mode', 'realtime') != 'realtime'
    params = {'out': str(out / bag_name), 'use_sim_time': bool(sim_clock)}
    return NodeEntry('recorder', 'recorder', params)


def run_scenario(sc: Scenario, out: Path, duration: float, *, record: bool = False,
                 until_reached: bool = False, settle: float = 0.0, timeout: float = 0.0,
                 bag_name: str = 'bag', say: Callable[[str], None] = print) -> RunResult:
    """Run `sc` (module docstring). duration: wall seconds (0 = until stopped) when not
    waiting for the goal; timeout: wall seconds for `until_reached` (0 = `duration`)."""
    from flexarm_nodes.runtime.launcher import ProcessGroup, node_argv

    out.mkdir(parents=True, exist_ok=True)
    (out / 'scenario.yaml').write_text(sc.path.read_text())
    entries = list(sc.nodes)
    if record:
        entries.insert(0, recorder_entry(sc, out, bag_name))
    group = ProcessGroup(log_dir=out / 'logs')
    events = timeline(sc)
    if until_reached and not sc.goals:
        from flexarm_nodes.errors import ConfigError

        raise ConfigError(f'{sc.path.name}: --until-reached needs at least one goal')
    sender = _Sender(sc, say, record) if events or until_reached else None
    limit = (timeout or duration) if until_reached else duration
    stop = {'now': False}
    # Ctrl-C and SIGTERM only set a flag: a KeyboardInterrupt raised inside the executor's
    # spin_once surfaces as a pybind RuntimeError and skipped the orderly stop
    previous = {sig: signal.signal(sig, lambda *_: stop.update(now=True))
                for sig in (signal.SIGINT, signal.SIGTERM)}
    result = RunResult(0, out, out / bag_name if record else None,
                       False if until_reached else None)
    t0 = time.monotonic()
    reached_at = None
    try:
        for entry in entries:
            child = group.start(entry.name, node_argv(entry.node, sc.node_params(entry),
                                                      sc.namespace, entry.remaps))
            say(f'started {entry.name} (pid {child.proc.pid}), log {child.log}')
        t0 = time.monotonic()
        while True:
            if stop['now']:
                result.interrupted = True
                break
            elapsed = time.monotonic() - t0
            if reached_at is not None and elapsed - reached_at >= settle:
                break
            if limit > 0 and elapsed >= limit:
                if until_reached:
                    result.code = 1
                    result.reason = (f'goal not reached within {limit:g} s '
                                     f'({sender.outcome_text()})')
                break
            ended = [c for c in group.children if c.proc.poll() is not None]
            if ended:
                # the caller prints the reason (one line); exit code 2 of a node is bad input
                c = ended[0]
                rc = c.proc.returncode
                result.code = 0 if rc == 0 and not until_reached else 2 if rc == 2 else 1
                tail = group.log_text(c.name).strip().splitlines()[-1:]
                result.reason = f'{c.name} exited with code {rc}' + \
                    (f': {tail[0]}' if tail and rc else '')
                if not result.code:
                    say(result.reason)
                break
            now_due, later = due(events, elapsed)
            # an event waits until its topic has a reader (nodes still starting up)
            events = [e for e in now_due if not sender.send(e.what, elapsed - e.at)] + later
            if sender is not None:
                sender.spin(POLL_S)
                if until_reached and reached_at is None and not events:
                    outcome = sender.last_outcome()
                    if outcome == 'reached':
                        reached_at = elapsed
                        result.reached = True
                        say(f'goal reached after {elapsed:.1f} s wall')
                    elif outcome in ('rejected', 'preempted'):
                        result.code = 1
                        result.reason = f'goal {outcome}: {sender.outcome_text()}'
                        break
            else:
                time.sleep(POLL_S)
    except KeyboardInterrupt:
        result.interrupted = True
    finally:
        result.exit_codes = group.stop()
        if sender is not None:
            sender.close()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
        result.wall_s = time.monotonic() - t0
    if until_reached and result.interrupted and not result.code:
        result.code = 1 if not result.reached else 0
        result.reason = result.reason or 'interrupted before the goal was reached'
    if record and result.exit_codes.get('recorder') not in (0, -2, -15, 130, 143, None):
        result.code = 1
        result.reason = result.reason or \
            f'recorder exited with code {result.exit_codes["recorder"]}'
    say('stopped: ' + ', '.join(f'{k} ({v})' for k, v in result.exit_codes.items()) +
        f'; logs in {out}')
    return result


class _Sender:
    """A small rclpy node in the bringup process publishing the scenario's goals and
    disturbances and following the goals on the planner's status."""

    def __init__(self, sc: Scenario, say: Callable[[str], None] = print,
                 recording: bool = False) -> None:
        import rclpy
        from rclpy.experimental import EventsExecutor

        from flexarm_msgs_py.convert import read_status
        from flexarm_msgs_py.qos import topic_qos
        from flexarm_msgs_py.topics import topic

        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx)
        self.node = rclpy.create_node('bringup', namespace=sc.namespace, context=self.ctx)
        self.pubs = {k: self.node.create_publisher(topic(k).msg_class(), topic(k).name,
                                                   topic_qos(k))
                     for k in ('goal', 'disturbance')}
        self.progress: list = []
        # [msg, last send time, progress, restarts seen] of the newest goal while it is not
        # done: resent while pending (not yet acknowledged, or lost by a restarted planner)
        self.active: list | None = None

        def on_status(msg) -> None:
            for entry in read_status(msg):
                if entry.name == 'mpc_planner':
                    for p in self.progress:
                        p.on_status(entry.values, entry.message)

        st = topic('status')
        self.node.create_subscription(st.msg_class(), st.name, on_status, topic_qos('status'))
        self.executor = EventsExecutor(context=self.ctx)
        self.executor.add_node(self.node)  # after creating every entity
        self.warned: set[int] = set()
        self.tag = f'bringup-{time.time_ns()}'
        self.say = say
        self.recording = recording

    def send(self, what, late: float) -> bool:
        """Publish a due event once its topic has a subscriber; False: try again later."""
        import numpy as np

        from flexarm_msgs_py import convert as cv
        from flexarm_msgs_py.topics import topic
        from flexarm_msgs_py.values import Wrench
        from flexarm_nodes.planning.progress import GoalProgress
        from flexarm_nodes.scenarios.schema import TimedGoal

        key = 'goal' if isinstance(what, TimedGoal) else 'disturbance'
        pub = self.pubs[key]
        waiting = 'a subscriber on ' + topic(key).name if pub.get_subscription_count() == 0 \
            else self._recorder_missing(key)
        if waiting:
            if late > LATE_WARN_S and id(what) not in self.warned:
                self.warned.add(id(what))
                print(f'{key} at {what.at:g} s still waiting for {waiting}', file=sys.stderr)
            return False
        if key == 'goal':
            msg = cv.make_joint_state([], 0, position=list(what.q))
            msg.header.frame_id = f'{self.tag}-{len(self.progress)}'
            self.progress.append(GoalProgress(msg.header.frame_id))
            self.active = [msg, time.monotonic(), self.progress[-1], 0]
            pub.publish(msg)
            self.say(f'goal {list(what.q)} sent ({late:.2f} s late)')
        else:
            pub.publish(cv.make_wrench(Wrench(what.link, np.array(what.force),
                                              np.array(what.torque))))
            self.say(f'disturbance on {what.link} sent ({late:.2f} s late)')
        return True

    def _recorder_missing(self, key: str) -> str:
        """'' once the recorder (when recording) reads the event's topic and the status and
        joint_states topics, so the bag holds the event and what the planner said of it; else
        what is still missing (a recorder subscribes on discovery, seconds late on a loaded
        machine)."""
        from flexarm_msgs_py.topics import topic

        if not self.recording:
            return ''
        for k in (key, 'status', 'joint_states'):
            name = self.node.resolve_topic_name(topic(k).name)
            if not any(i.node_name == 'recorder'
                       for i in self.node.get_subscriptions_info_by_topic(name)):
                return f'the recorder on {name}'
        return ''

    def last_outcome(self) -> str:
        return self.progress[-1].outcome if self.progress else 'pending'

    def outcome_text(self) -> str:
        if not self.progress:
            return 'no goal sent: no mpc_planner listening'
        p = self.progress[-1]
        v = p.latest
        return (f'{p.outcome}{": " + p.reason if p.reason else ""}; state '
                f'{v.get("state", "?")}, distance {v.get("distance", "?")} rad')

    def spin(self, timeout: float) -> None:
        self.executor.spin_once(timeout_sec=timeout)
        # a message published right after discovery can be lost before the reader has
        # matched the writer, and a restarted planner has lost its goal: resend the newest
        # goal (same id) while the planner's status does not acknowledge it
        u = self.active
        if u is None or u[2].done:
            self.active = None
            return
        if u[2].restarts > u[3]:
            u[3] = u[2].restarts
            self.say('the planner restarted without the goal: resending it')
        now = time.monotonic()
        if u[2].outcome == 'pending' and now - u[1] >= GOAL_RESEND_S:
            self.pubs['goal'].publish(u[0])
            u[1] = now

    def close(self) -> None:
        self.executor.shutdown()
        self.node.destroy_node()
        if self.ctx.ok():
            import rclpy

            rclpy.shutdown(context=self.ctx)
