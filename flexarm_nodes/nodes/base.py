"""FlexarmNode: what every flexarm node shares, so a node file is only its wiring.

- parameters: the node's settings classes (cores' first, then its own node settings) are
  declared through nodes/params.py; ``self.config`` holds the built settings objects,
  ``self.settings`` the node's own; an accepted runtime change goes to
  :meth:`FlexarmNode.apply_settings` (which hands it to the cores or raises ValueError with
  the reason, rejecting it);
- the wire contract: :meth:`publisher` / :meth:`subscribe` on flexarm_msgs_py topic keys
  (names and QoS from the contract, high-rate streams decoded by nodes/streams.py);
- inputs: a malformed or non-finite message is counted by reason (control/inputs.py) and
  logged, throttled (:meth:`reject`);
- logging: :meth:`warn_throttled` gates on the clock before it calls the logger (rclpy's own
  ``throttle_duration_sec`` inspects the caller's source on every call, ≈ 2 ms, so a warning
  repeated every 500 Hz cycle would itself overload the node);
- lockstep: the last output per stamp is remembered, a resent sample with that stamp is
  answered again and never re-stepped (:class:`Answers`); see docs/architecture.md, Timing
  and lockstep protocol;
- outputs: :meth:`finite_or` never lets a non-finite value out (counted, the node's safe
  value published instead, reported on status);
- status: one StatusEntry per message, named after the node, every ``status_period``;
- diagnostics: the node's latest health entry also goes to ``/diagnostics`` (the
  diagnostic aggregator's and rqt_robot_monitor's topic) as one DiagnosticStatus named
  ``'<fully qualified node name>: health'`` (diagnostic_updater's "node: task" form),
  hardware_id = the robot, every DIAGNOSTICS_PERIOD_S and at once when its level changes;
  events (``publish_status(..., health=False)``) stay on ``status`` only;
- the process runner's interface (runtime/node_main.py): ``exit_code``, ``close()``,
  ``thread_priority``.
"""
from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np
from rclpy.node import Node

from flexarm_msgs_py.convert import make_status
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level, StatusEntry
from flexarm_nodes.control.inputs import InputCounters
from flexarm_nodes.nodes.params import CheckedParameters, SettingsSet, declare_all, source_specs
from flexarm_nodes.nodes.streams import PolledStream, subscribe_stream
from flexarm_nodes.parameters import param

WARN_THROTTLE_S = 1.0
INPUT_LOSS_S = 1.0        # a watched input silent this long (wall time) is reported lost
DEFAULT_ROBOT = 'tudora3'
DIAGNOSTICS_PERIOD_S = 1.0  # /diagnostics interval (wall time), diagnostic_updater's default
DIAGNOSTICS_TASK = 'health'  # the task part of the DiagnosticStatus name '<node>: <task>'


# ---------------------------------------------------------------- shared node settings
@dataclass(frozen=True)
class NodeSettings:
    """Parameters of every flexarm node."""

    thread_priority: int = field(default=0, metadata=param(
        'SCHED_FIFO priority of every thread of this process (0 = normal scheduling; needs '
        'CAP_SYS_NICE or an rtprio limit, else a warning and normal scheduling)', '', low=0,
        high=99, read_only=True))


@dataclass(frozen=True)
class StatusSettings(NodeSettings):
    """A node that publishes its status periodically."""

    status_period: float = field(default=0.5, metadata=param(
        'periodic status interval (wall time)', 's', low=0.01, high=60.0, read_only=True))


@dataclass(frozen=True)
class RobotSettings:
    """A node that needs the robot's model."""

    robot: str = field(default=DEFAULT_ROBOT, metadata=param(
        'shipped robot name or path of a robot YAML', read_only=True))


@dataclass(frozen=True)
class LockstepSettings:
    """A node that can run in plant_sim's lockstep protocol."""

    lockstep: bool = field(default=False, metadata=param(
        'lockstep: step k runs once the inputs stamped t_k have arrived (plant_sim lockstep '
        'protocol)', read_only=True))


# ---------------------------------------------------------------- lockstep answers
class Answers:
    """The last output per stamp. A sample stamped at or before the last computed step is
    not stepped again; one with exactly that stamp (a lockstep resend) is answered again."""

    def __init__(self) -> None:
        self.stamp_ns: int | None = None
        self.outputs: list[tuple[Any, Any]] = []
        self.resends = 0

    def done(self, stamp_ns: int) -> bool:
        """Step `stamp_ns` was computed already (or a later one)."""
        return self.stamp_ns is not None and stamp_ns <= self.stamp_ns

    def answer(self, stamp_ns: int) -> bool:
        """If step `stamp_ns` was computed already: publish its outputs again (when it is the
        last one), count the resend and return True; else False (step it)."""
        if not self.done(stamp_ns):
            return False
        if stamp_ns == self.stamp_ns:
            for pub, msg in self.outputs:
                pub.publish(msg)
        self.resends += 1
        return True

    def publish(self, stamp_ns: int, outputs: Sequence[tuple[Any, Any]]) -> None:
        """Publish the outputs of step `stamp_ns` and remember them."""
        self.stamp_ns, self.outputs = stamp_ns, list(outputs)
        for pub, msg in self.outputs:
            pub.publish(msg)


# ---------------------------------------------------------------- the node base
class FlexarmNode(CheckedParameters, Node):
    """Base of every flexarm node (module docstring). Subclasses set `node_settings` (their
    own settings dataclass) and `core_settings` (the cores' settings classes, or (class,
    group) pairs for part of one); `publishes_status` False for a node without status."""

    node_settings: ClassVar[type] = NodeSettings
    core_settings: ClassVar[tuple] = ()
    publishes_status: ClassVar[bool] = True
    #: inputs whose loss (no message for INPUT_LOSS_S of wall time after the first one) the
    #: node reports on status: level WARN, '<key>_age_s', 'no <key> for … s' in the message
    watched_inputs: ClassVar[tuple[str, ...]] = ()

    def __init__(self, name: str, parameter_overrides=None, **kwargs) -> None:
        super().__init__(name, parameter_overrides=parameter_overrides or [], **kwargs)
        self._exit_code: int | None = None
        self.counters = InputCounters()
        self.answers = Answers()
        self.nonfinite_outputs = 0
        self.events: list[str] = []
        self._last_rx: dict[str, float] = {}
        self._warned_at: dict[str, float] = {}
        self._polled: list[tuple[str, PolledStream]] = []
        # created with the node, so subscribers have matched it before its first message
        self._status_pub = self.publisher('status') if self.publishes_status else None
        self._diag_pub = self.publisher('diagnostics') if self.publishes_status else None
        self._health: StatusEntry | None = None
        sources = (*self.core_settings, self.node_settings)
        self.config = SettingsSet(sources, declare_all(self, source_specs(sources),
                                                       self._on_parameters))
        from rclpy.clock import Clock, ClockType

        if isinstance(self.settings, StatusSettings):
            self.create_timer(self.settings.status_period, self.periodic_status,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))
        if self._diag_pub is not None:
            self.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics,
                              clock=Clock(clock_type=ClockType.STEADY_TIME))

    # ------------------------------------------------------------ settings
    @property
    def settings(self):
        """The node's own settings (an instance of `node_settings`)."""
        return self.config[self.node_settings]

    def _on_parameters(self, values: dict[str, Any]) -> None:
        new = self.config.changed(values)     # ConfigError (a ValueError): rejected
        self.apply_settings(new, set(values))
        self.config = new
        self.events.append('parameters changed: ' + ', '.join(sorted(values)))

    def apply_settings(self, new: SettingsSet, changed: set[str]) -> None:
        """Apply an accepted runtime change (`changed` parameter names; `new` the settings
        after it) to the cores, or raise ValueError with the reason to reject it. The
        default takes node settings as they are (read where they are used)."""

    # ------------------------------------------------------------ runner interface
    @property
    def exit_code(self) -> int | None:
        """None while the node runs; the process exit code once it has finished."""
        return self._exit_code

    def request_exit(self, code: int) -> None:
        """Finish the node with exit code `code` (the first request wins)."""
        if self._exit_code is None:
            self._exit_code = int(code)

    @property
    def thread_priority(self) -> int:
        """The SCHED_FIFO priority this node asks for (0 = normal scheduling)."""
        return int(self.settings.thread_priority)

    def close(self) -> None:
        """Release what the node holds (bags, threads) before it is destroyed."""

    # ------------------------------------------------------------ the wire contract
    def publisher(self, key: str):
        """A publisher on contract topic `key` (its name and QoS from flexarm_msgs_py)."""
        spec = topic(key)
        return self.create_publisher(spec.msg_class(), spec.name, topic_qos(key))

    def subscribe(self, key: str, callback: Callable, wanted: Callable[[], bool] | None = None,
                  on_bad: Callable[[str, Exception], None] | None = None,
                  messages: bool = False):
        """Subscribe to contract topic `key` (nodes/streams.py: high-rate streams decoded
        from their bytes; `messages` = rclpy message objects instead, for rare inputs such
        as goals); a sample that does not decode goes to `on_bad` (default :meth:`reject`)."""
        if key in self.watched_inputs:
            callback = self._watched(key, callback)
        if messages:
            spec = topic(key)
            return self.create_subscription(spec.msg_class(), spec.name, callback,
                                            topic_qos(key))
        return subscribe_stream(self, key, callback, on_bad or self.reject, wanted)

    def polled(self, key: str, clock=None) -> PolledStream:
        """JointState contract topic `key` taken on demand (nodes/streams.py PolledStream):
        call :meth:`poll` when the node needs the newest sample."""
        stream = PolledStream(self, key, clock)
        self._polled.append((key, stream))
        return stream

    def poll(self, stream: PolledStream):
        """Take `stream`'s newest sample (a watched input is noted as received); the
        LatestSample it fills."""
        if stream.poll():
            for key, s in self._polled:
                if s is stream and key in self.watched_inputs:
                    self._last_rx[key] = time.monotonic()
        return stream.latest

    def destroy_node(self) -> None:
        for _, stream in self._polled:
            stream.destroy()
        self._polled = []
        super().destroy_node()

    def _watched(self, key: str, callback: Callable) -> Callable:
        rx, clock = self._last_rx, time.monotonic

        def noted(msg) -> None:
            rx[key] = clock()
            callback(msg)
        return noted

    def lost_inputs(self) -> list[tuple[str, float]]:
        """(key, wall seconds since its last message) of every watched input that went
        silent for longer than INPUT_LOSS_S (a dead plant, a stopped sensor stream)."""
        now = time.monotonic()
        return [(k, now - t) for k, t in self._last_rx.items() if now - t > INPUT_LOSS_S]

    def reject(self, key: str, err: Exception) -> None:
        """An input message of `key` ignored: counted by reason, logged (throttled)."""
        why = self.counters.bad(key, err)
        self.warn_throttled(f'reject:{key}', f'ignored {key} message ({why}): {err}')

    def warn_throttled(self, key: str, text: str, period: float = WARN_THROTTLE_S) -> bool:
        """Log `text` as a warning unless a warning of `key` was logged less than `period`
        wall seconds ago; True if logged. Costs a dict look-up when throttled."""
        now = time.monotonic()
        if now - self._warned_at.get(key, -np.inf) < period:
            return False
        self._warned_at[key] = now
        self.get_logger().warning(text)
        return True

    def finite_or(self, value, safe, what: str) -> np.ndarray:
        """`value` if every entry is finite; else `safe` (counted, reported on status)."""
        value = np.asarray(value, dtype=float)
        if np.all(np.isfinite(value)):
            return value
        self.nonfinite_outputs += 1
        self.events.append(f'non-finite {what} replaced by the safe value')
        return np.asarray(safe, dtype=float)

    # ------------------------------------------------------------ status
    def periodic_status(self) -> None:
        """Called every status_period (nodes with StatusSettings): publish the status."""

    def input_values(self) -> dict[str, Any]:
        """Status values every node reports: answered resends, ignored inputs by reason,
        replaced non-finite outputs, the last event."""
        values = {'resends_answered': self.answers.resends,
                  'ignored_total': self.counters.total_ignored(),
                  'nonfinite_outputs': self.nonfinite_outputs}
        values.update(self.counters.values())
        if self.events:
            values['last_event'] = self.events[-1]
        return values

    def inputs_level(self) -> Level:
        """WARN once an input was ignored or an output replaced, else OK."""
        bad = self.counters.total_ignored() or self.nonfinite_outputs or self.lost_inputs()
        return Level.WARN if bad else Level.OK

    def publish_status(self, stamp_ns: int, level: Level, message: str,
                       values: dict[str, Any], hardware_id: str = '', *,
                       health: bool = True) -> None:
        """Publish one StatusEntry named after this node on `status` (a lost watched input
        raises the level to WARN and is named in the message). A `health` entry (not an
        event) is also the node's state on ``/diagnostics`` (module docstring)."""
        lost = self.lost_inputs()
        if lost:
            level = max(level, Level.WARN)
            message = '; '.join([message] + [f'no {k} for {age:.1f} s' for k, age in lost])
        now = time.monotonic()
        values = {**values, **{f'{k}_age_s': f'{now - t:.3f}' for k, t in self._last_rx.items()}}
        entry = StatusEntry(self.get_name(), level, message, hardware_id,
                            {str(k): str(v) for k, v in values.items()})
        self._status_pub.publish(make_status(stamp_ns, [entry]))
        if health:
            changed = self._health is None or self._health.level != entry.level
            self._health = entry
            if changed:
                self._publish_diagnostics()

    def diagnostic_status(self) -> StatusEntry:
        """This node's DiagnosticStatus for ``/diagnostics``: the latest health entry (OK
        'starting' before the first one) under '<fully qualified name>: health', with the
        robot as hardware_id ('none' for a node without one)."""
        robot = self.settings.robot if isinstance(self.settings, RobotSettings) else ''
        hardware_id = robot_name(robot) if robot else 'none'
        name = f'{self.get_fully_qualified_name()}: {DIAGNOSTICS_TASK}'
        h = self._health
        if h is None:
            return StatusEntry(name, Level.OK, 'starting', hardware_id, {})
        return StatusEntry(name, h.level, h.message, hardware_id, h.values)

    def _publish_diagnostics(self) -> None:
        if self._diag_pub is not None:
            self._diag_pub.publish(make_status(self.get_clock().now().nanoseconds,
                                               [self.diagnostic_status()]))


def robot_name(robot: str) -> str:
    """A robot parameter (shipped name or path of a robot YAML) as a hardware id."""
    from pathlib import PurePath

    return PurePath(robot).stem if robot.endswith(('.yaml', '.yml')) else robot
