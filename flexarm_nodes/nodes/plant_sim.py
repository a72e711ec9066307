"""plant_sim: the simulated arm on the wire (docs/architecture.md: Layers, Timing and lockstep
protocol).

Thin node around :class:`flexarm_nodes.sim.loop.SimLoop`: declares and validates parameters,
converts messages with flexarm_msgs_py, drives the loop in one of three clock modes and
publishes. Per sensor sample k (stamp t_k): ``/clock`` (lockstep/freerun), then
``joint_states``, ``strain``, ``tip_accel`` (robots with an accelerometer); at ``tf_rate``
(sim time) ``/tf`` (every link, elastic segments included, sim/link_frames.py) and
``joint_states_full`` (every movable URDF joint, for a robot_state_publisher), both stamped
t_k; once, latched: ``/tf_static`` (world → base_link, tip and sensor frames) and
``robot_description``.

- realtime: a wall-clock timer; the samples due since the last tick are simulated (catch up by
  steps, backlog beyond ``max_catchup`` skipped and counted as overruns) while the command
  gate allows (``gate_commands``: integrate only while motor_effort keeps up, else hold sim
  time; a silent stream is braked; sim/command_gate.py); stamps are start time (system
  clock) + t_k; no /clock.
- lockstep: /clock; advance t_k → t_{k+1} only when every topic in ``lockstep_inputs`` has
  delivered a message stamped t_k; republish the t_k set every ``lockstep_resend`` s while
  waiting; after ``lockstep_timeout`` s (0 = never) proceed with the held inputs (a miss).
- freerun: /clock; simulate as fast as possible, held inputs (zero-order hold); with a torque
  loop present the command gate paces it as in realtime (a controller slower than the plant
  holds sim time instead of being integrated over stale periods; a silent stream is braked
  and the plant runs free). With ``command_timeout`` 0 (no watchdog) inputs are held ungated.

The plant owns sim time: it never uses sim time itself (``use_sim_time`` is forced off, so it
never subscribes to /clock). The watchdog clock is sim time in realtime/lockstep and the
monotonic wall clock in freerun.
"""
from __future__ import annotations

import sys
import time
from dataclasses import dataclass, field

from rclpy.parameter import Parameter

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.cdr import encode_imu
from flexarm_msgs_py.errors import ContractError
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level
from flexarm_nodes.errors import ConfigError, FlexarmError
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.robot_facts import accel_noise_variance
from flexarm_nodes.nodes.base import FlexarmNode, RobotSettings, StatusSettings
from flexarm_nodes.parameters import param
from flexarm_nodes.runtime.node_main import run_node
from flexarm_nodes.sim.command_gate import CommandGate
from flexarm_nodes.sim.config import SimConfig
from flexarm_nodes.sim.deadlines import CommandDeadlines
from flexarm_nodes.sim.errors import SimError
from flexarm_nodes.sim.link_frames import SimTimeRate, moving_frames, static_frames
from flexarm_nodes.sim.lockstep import Action, LockstepGate
from flexarm_nodes.sim.loop import SensorSample, SimLoop
from flexarm_nodes.sim.pacing import RateGate, RealtimePacer, RtfMeter
from flexarm_nodes.sim.urdf import minimal_urdf

CLOCK_MODES = ('realtime', 'lockstep', 'freerun')
LOCKSTEP_TOPICS = ('motor_effort', 'pzt_voltage')
FREERUN_BATCH_S = 0.005  # wall time simulated per freerun timer tick before yielding
POLL_S = 0.01            # lockstep resend/timeout poll period [s]
EVENT_MIN_S = 0.1        # at most 10 event status messages per second
STOP_LINGER_S = 0.5      # after stop_after: keep the process up so reliable messages arrive
DEADLINE_WARMUP_NS = cv.NS_PER_S  # realtime deadlines count from t = 1 s (start-up before)
GATE_WAIT_S = 0.1        # command gate's wait for an answer when the watchdog is off [s]


def _lockstep_inputs_reason(value) -> str | None:
    bad = [v for v in value if v not in LOCKSTEP_TOPICS]
    if bad:
        return f'unknown topic {bad[0]!r}; expected a subset of {", ".join(LOCKSTEP_TOPICS)}'
    return None


@dataclass(frozen=True)
class PlantSimSettings(StatusSettings, RobotSettings):
    """plant_sim's own parameters (the simulation's are SimConfig)."""

    clock_mode: str = field(default='realtime', metadata=param(
        'realtime (wall clock), lockstep (step when the commands stamped t_k arrived, '
        'publishes /clock), freerun (as fast as possible, publishes /clock)',
        choices=CLOCK_MODES, read_only=True))
    marker_rate: float = field(default=30.0, metadata=param(
        'arm_markers rate in wall time (0 = off)', 'Hz', low=0.0, high=100.0, read_only=True))
    lockstep_inputs: tuple[str, ...] = field(default=('motor_effort',), metadata=param(
        'topics that must deliver a message stamped t_k before lockstep advances (subset of '
        'motor_effort, pzt_voltage)', read_only=True, check=_lockstep_inputs_reason))
    lockstep_resend: float = field(default=0.2, metadata=param(
        'while waiting longer than this, republish the t_k sensor set (0 = never)', 's',
        low=0.0, high=60.0, read_only=True))
    lockstep_timeout: float = field(default=0.0, metadata=param(
        'give up waiting after this and proceed with the held commands, counting a miss '
        '(0 = wait forever)', 's', low=0.0, high=3600.0, read_only=True))
    max_rtf: float = field(default=0.0, metadata=param(
        'freerun: cap the real-time factor, e.g. so recorders keep up (0 = as fast as '
        'possible)', '', low=0.0, high=1e4, read_only=True))
    gate_commands: bool = field(default=True, metadata=param(
        'realtime and freerun: integrate only while motor_effort keeps up (hold sim time for '
        'a late answer instead of integrating stale commands; a stream silent for '
        'command_timeout is braked at once and the plant runs on: at wall pace in realtime, '
        'free in freerun; freerun with command_timeout 0 holds its inputs ungated)',
        read_only=True))
    max_command_lag: int = field(default=1, metadata=param(
        'realtime/freerun, gate_commands: integrate [t_k, t_k+1) only once a motor_effort stamped '
        't_k-L or later has arrived', 'samples', low=0, high=100, read_only=True))
    max_pzt_lag: int = field(default=0, metadata=param(
        'realtime/freerun, gate_commands, robots with a PZT: integrate [t_k, t_k+1) only once '
        'a pzt_voltage stamped t_k-L or later has arrived while that stream is present (an '
        'L-type PZT feedback answering late turns into excitation: one sample more of delay '
        'and piezo_link rings at the gauge limit)', 'samples', low=0, high=100,
        read_only=True))
    max_catchup: int = field(default=20, metadata=param(
        'realtime: most sensor periods simulated per timer tick; a larger backlog is skipped '
        'and counted as an overrun', 'samples', low=1, high=10000, read_only=True))
    initial_q: tuple[float, ...] = field(default=(), metadata=param(
        'start joint positions (empty = zeros)', 'rad', read_only=True))
    initial_elastic: tuple[float, ...] = field(default=(), metadata=param(
        'start elastic coordinates in the model order (empty = static equilibrium)',
        'model units', read_only=True))
    marker_exaggeration: float = field(default=1.0, metadata=param(
        'deflection scale factor of arm_markers', '', low=0.0, high=1000.0))
    world_frame: str = field(default='world', metadata=param(
        'frame id of arm_markers and root of /tf (world -> base_link on /tf_static)',
        read_only=True))
    frame_prefix: str = field(default='', metadata=param(
        "prefix of every /tf frame id but world_frame (e.g. 'arm2/'; '' = none)",
        read_only=True))
    tf_rate: float = field(default=50.0, metadata=param(
        '/tf and joint_states_full rate in sim time (0 = off)', 'Hz', low=0.0, high=1000.0,
        read_only=True))
    accel_frame: str = field(default='', metadata=param(
        "frame id of tip_accel ('' = the robot's)", read_only=True))
    wait_for_subscribers: int = field(default=0, metadata=param(
        'realtime/freerun: hold t = 0 until joint_states, strain (and tip_accel) each have '
        'this many subscribers (0 = start at once)', '', low=0, high=1000, read_only=True))
    wait_for_commands: bool = field(default=False, metadata=param(
        'realtime/freerun: also hold t = 0 until motor_effort (and pzt_voltage on a robot '
        'with PZTs) each have a publisher (a controller graph started first is connected '
        'before the arm moves)', read_only=True))
    stop_after: float = field(default=0.0, metadata=param(
        'exit (code 0) when sim time reaches this (0 = run until stopped)', 's', low=0.0,
        high=1e6, read_only=True))


class PlantSim(FlexarmNode):
    """The plant_sim node (see module docstring)."""

    node_settings = PlantSimSettings
    core_settings = (SimConfig,)

    def __init__(self, parameter_overrides=None, **node_kwargs) -> None:
        super().__init__('plant_sim', parameter_overrides, **node_kwargs)
        self._own_time()
        p, config = self.settings, self.config[SimConfig]
        self.mode = p.clock_mode
        plant = _build(p.robot, config.seed)
        q0 = list(p.initial_q) or None
        el0 = list(p.initial_elastic) or None
        if q0 is not None and len(q0) != plant.n_joints:
            raise ConfigError(f'initial_q = {q0}: expected {plant.n_joints} values '
                              f'({", ".join(plant.joint_names)}) [rad]')
        if el0 is not None and len(el0) != len(plant.elastic_names):
            raise ConfigError(f'initial_elastic = {el0}: expected '
                              f'{len(plant.elastic_names)} values '
                              f'({", ".join(plant.elastic_names)})')
        self.loop = SimLoop(plant, config)
        self.loop.reset(q0, el0)
        self.plant = plant
        self.accel_frame = p.accel_frame or plant.accel_frame
        self.stamp_base_ns = self.get_clock().now().nanoseconds if self.mode == 'realtime' \
            else 0
        self._pubs()
        self._subs()
        self._msgs = _SampleMessages(plant.joint_names, plant.gauge_names, self.accel_frame,
                                     self._accel_variance(plant))
        self.rtf = RtfMeter()
        self._event_gate = RateGate(EVENT_MIN_S)
        self._marker_gate = RateGate(1.0 / p.marker_rate) if p.marker_rate > 0 else None
        self._tf_gate = SimTimeRate(p.tf_rate)
        self._events: list[str] = []
        self._stale_seen = 0
        self._last: SensorSample | None = None
        self.bad_disturbances = 0
        self.malformed_commands = 0     # command samples that did not decode
        self.deadlines = CommandDeadlines(('motor_effort', 'pzt_voltage') if plant.pzt_names
                                          else ('motor_effort',), config.period,
                                          count_from_ns=self.stamp_base_ns + DEADLINE_WARMUP_NS)
        self._started = p.wait_for_subscribers == 0 and not p.wait_for_commands
        self._stopped_at: float | None = None
        self.pacer = RealtimePacer(config.period, time.monotonic(), p.max_catchup)
        # freerun with max_rtf > 0: paced at max_rtf × real time, never skipping samples
        self.rtf_cap = RealtimePacer(config.period / p.max_rtf, time.monotonic(),
                                     2**62) if p.max_rtf > 0 else None
        self.gate = LockstepGate(p.lockstep_inputs, p.lockstep_resend, p.lockstep_timeout)
        self.cmd_gate = CommandGate(config.period_ns, p.max_command_lag,
                                    config.command_timeout or GATE_WAIT_S) \
            if p.gate_commands and (self.mode == 'realtime' or (
                self.mode == 'freerun' and config.command_timeout > 0)) else None
        # the PZT voltage stream paces the plant the same way (while it is present)
        self.pzt_gate = CommandGate(config.period_ns, p.max_pzt_lag,
                                    config.command_timeout or GATE_WAIT_S) \
            if self.cmd_gate is not None and plant.pzt_names else None
        self._publish_sample(self.loop.sample())
        if self.mode == 'realtime':
            self.pacer.start = time.monotonic()
            self.create_timer(config.period, self._quiet(self._realtime_tick))
        elif self.mode == 'lockstep':
            self.gate.begin(self.loop.t_ns, time.monotonic())
            self.create_timer(POLL_S, self._quiet(self._lockstep_poll))
        else:
            self.create_timer(0.001, self._quiet(self._freerun_tick))
        self.get_logger().info(
            f'{plant.name}: {self.mode}, sensors {config.sensor_rate:g} Hz, internal '
            f'{1 / config.internal_dt:g} Hz, joints {", ".join(plant.joint_names)}')

    # ------------------------------------------------------------ set-up
    def _own_time(self) -> None:
        """The plant owns sim time: never run on /clock (use_sim_time forced off)."""
        if self.get_parameter('use_sim_time').value:
            self.get_logger().warning('use_sim_time ignored: plant_sim publishes /clock and '
                                      'runs on the wall clock')
            self.set_parameters([Parameter('use_sim_time', Parameter.Type.BOOL, False)])

    def _pubs(self) -> None:
        pub = self.publisher
        self.pub_joints = pub('joint_states')
        self.pub_strain = pub('strain')
        self.pub_accel = pub('tip_accel') if self.accel_frame else None
        self.pub_markers = pub('arm_markers')
        self.pub_clock = pub('clock') if self.mode != 'realtime' else None
        pub_desc = pub('robot_description')
        urdf = self.plant.urdf() or minimal_urdf(self.plant.name, self.plant.kinematics(),
                                                 self.plant.joint_names)
        pub_desc.publish(cv.make_string(urdf))
        self._pub_desc = pub_desc
        self.pub_tf = pub('tf') if self.settings.tf_rate > 0 else None
        self.pub_full = pub('joint_states_full') if self.settings.tf_rate > 0 else None
        self._full_names = self.plant.description_joint_state()[0]
        pub_static = pub('tf_static')
        pub_static.publish(cv.make_tf_message(self.stamp_base_ns, static_frames(
            self.plant, self.settings.world_frame, self.settings.frame_prefix)))
        self._pub_static = pub_static

    def _subs(self) -> None:
        def malformed(key, err):
            self.malformed_commands += 1
            self._event(f'{key} dropped: {err}')

        for key, cb in (('motor_effort', self._on_torque), ('pzt_voltage', self._on_pzt),
                        ('disturbance', self._on_disturbance)):
            self.subscribe(key, self._quiet(cb), on_bad=malformed)

    @staticmethod
    def _accel_variance(plant) -> float:
        return accel_noise_variance(plant)

    def _quiet(self, fn):
        """Callback wrapper: Ctrl-C or the context shutting down mid-callback ends the node
        cleanly (exit 0) instead of a traceback."""
        def wrapped(*args):
            try:
                fn(*args)
            except KeyboardInterrupt:
                self.request_exit(0)
            except Exception:
                if self.context.ok():
                    raise
                self.request_exit(0)
        return wrapped

    # ------------------------------------------------------------ inputs
    def _cmd_now(self) -> float:
        return time.monotonic() if self.mode == 'freerun' else self.loop.t

    def _on_torque(self, msg) -> None:
        self._on_command('motor_effort', self.loop.offer_torque, msg)

    def _on_pzt(self, msg) -> None:
        self._on_command('pzt_voltage', self.loop.offer_pzt, msg)

    def _on_command(self, key: str, offer, msg) -> None:
        stamp = cv.stamp_to_ns(msg.header.stamp)
        if not offer(msg.name, msg.effort, self._cmd_now(), stamp):
            # a dropped sample is no answer: it never releases a lockstep or realtime step
            self._event(f'{key} dropped: {self._last_drop(key)}')
            return
        gate = self.cmd_gate if key == 'motor_effort' else self.pzt_gate
        if self.mode == 'realtime':
            self.deadlines.answered(key, stamp, time.monotonic())
            if gate is not None:
                gate.answered(stamp - self.stamp_base_ns)
                self._realtime_catch_up()
        elif self.mode == 'freerun' and gate is not None:
            gate.answered(stamp - self.stamp_base_ns)
            self._freerun_tick()        # run on at once: the answer releases the next periods
        if self.mode == 'lockstep' and self.gate.arrive(key, stamp) and self.gate.ready():
            self._lockstep_step()

    def _last_drop(self, key: str) -> str:
        held = self.loop.torque_cmd if key == 'motor_effort' else self.loop.pzt_cmd
        return held.last_error

    def _on_disturbance(self, msg) -> None:
        try:
            wrench = cv.read_wrench(msg, self.plant.link_names)
        except ContractError as err:
            self.bad_disturbances += 1
            self._event(f'disturbance rejected: {err}')
            return
        self.loop.disturb(wrench)
        self.get_logger().info(f'disturbance on {wrench.link} for '
                               f'{self.loop.config.disturbance_duration:g} s from t = '
                               f'{self.loop.t:.4f} s')
        if self._event_gate.due(time.monotonic()):
            self._status(force=True)

    # ------------------------------------------------------------ driving
    def _advance(self, now: float) -> None:
        try:
            sample = self.loop.advance(now)
        except (SimError, FlexarmError, ValueError) as err:
            self.get_logger().error(f'simulation stopped: {err}')
            self.request_exit(1)
            return
        self._publish_sample(sample)
        stop = self.settings.stop_after
        if stop > 0 and self.loop.t >= stop - 1e-12 and self._stopped_at is None:
            self._status(force=True)
            self._stopped_at = time.monotonic()
            self.create_timer(STOP_LINGER_S, self._quiet(self._finish))

    def _finish(self) -> None:
        """Exit after stop_after once the last messages had time to be delivered."""
        self.request_exit(0)

    @property
    def _running(self) -> bool:
        return self.exit_code is None and self._stopped_at is None

    def _waiting_for_subscribers(self) -> bool:
        """realtime/freerun hold t = 0 until every sensor topic has `wait_for_subscribers`
        matched readers and, with `wait_for_commands`, every command topic a publisher."""
        if self._started:
            return False
        if self._start_blockers():
            return True
        self._started = True
        self.pacer.start = time.monotonic()
        if self.rtf_cap is not None:
            self.rtf_cap.start = self.pacer.start
        return False

    def _start_blockers(self) -> list[str]:
        """What t = 0 still waits for ('subscribers of joint_states', 'a publisher of
        motor_effort', ...); empty when the simulation may start."""
        out = []
        sensors = [('joint_states', self.pub_joints), ('strain', self.pub_strain)] + (
            [('tip_accel', self.pub_accel)] if self.pub_accel is not None else [])
        need = self.settings.wait_for_subscribers
        out += [f'{need} subscribers of {key}' for key, pub in sensors
                if pub.get_subscription_count() < need]
        if self.settings.wait_for_commands:
            keys = ('motor_effort', 'pzt_voltage') if self.plant.pzt_names else ('motor_effort',)
            out += [f'a publisher of {key}' for key in keys
                    if self.count_publishers(topic(key).name) == 0]
        return out

    def _realtime_tick(self) -> None:
        if self._waiting_for_subscribers() or not self._running:
            return          # (after stop_after the backlog is no overrun)
        before = self.pacer.overruns
        n = self.pacer.due(time.monotonic())
        if self.pacer.overruns != before:
            self._event(f'realtime overrun at t = {self.loop.t:.3f} s: {self.pacer.skipped} '
                        'samples skipped so far (sim time lags wall time)')
        done = self._realtime_steps(n)
        if done < n and self._gates_waiting():
            # held for a late motor_effort: these periods are not simulated later (sim time
            # slows) — never integrated in a burst on a command computed from an old state
            self.pacer.hold(n - done - 1)

    def _gates_allow(self) -> bool:
        """May the plant integrate the next period (every present command stream within its
        lag)? Both gates are asked, so each keeps its own wait."""
        now, t_ns = time.monotonic(), self.loop.t_ns
        ok = True
        for gate in (self.cmd_gate, self.pzt_gate):
            if gate is not None and not gate.may_step(t_ns, now):
                ok = False
        if ok and self.cmd_gate is not None:
            # a silent stream is stale now: brake at once, never coast on its last torque
            self.loop.commands_absent = self.cmd_gate.absent
        return ok

    def _gates_waiting(self) -> bool:
        return any(g is not None and g.waiting for g in (self.cmd_gate, self.pzt_gate))

    def _realtime_steps(self, n: int) -> int:
        """Simulate up to n due periods while the command gates allow; returns how many."""
        gated, done = self.cmd_gate is not None, 0
        while done < n and self._running:
            if gated and not self._gates_allow():
                break
            self._advance(self.loop.t)
            self.pacer.advanced(1)
            done += 1
        return done

    def _realtime_catch_up(self) -> None:
        """An answer arrived: simulate the periods that are due and that it releases."""
        if self._started and self._running:
            self._realtime_steps(self.pacer.due(time.monotonic()))

    def _freerun_tick(self) -> None:
        if self._waiting_for_subscribers():
            return
        end = time.monotonic() + FREERUN_BATCH_S
        cap, gated = self.rtf_cap, self.cmd_gate is not None
        while self._running:
            # as in realtime: wait for the torque (and PZT) loop, which paces the plant, rather
            # than integrate on a stale command; a silent stream is braked, and runs free
            if gated and not self._gates_allow():
                break
            if cap is not None:
                if cap.due(time.monotonic()) == 0:
                    break
                cap.advanced(1)
            self._advance(time.monotonic())
            if time.monotonic() >= end:
                break

    def _lockstep_step(self) -> None:
        if not self._running:
            return
        self._advance(self.loop.t)
        self.gate.begin(self.loop.t_ns, time.monotonic())

    def _lockstep_poll(self) -> None:
        if not self._running:
            return
        action = self.gate.poll(time.monotonic())
        if action is Action.STEP:
            self._lockstep_step()
        elif action is Action.RESEND:
            self._publish_sample(self._last, resend=True)
        elif action is Action.TIMEOUT:
            self._event(f'lockstep miss at t = {self.loop.t:.4f} s: no '
                        f'{", ".join(self.gate.missing())} stamped t_k; holding commands')
            self._lockstep_step()

    # ------------------------------------------------------------ outputs
    def _publish_sample(self, s: SensorSample, resend: bool = False) -> None:
        self._last = s
        stamp = self.stamp_base_ns + s.stamp_ns
        m = self._msgs
        if self.pub_clock is not None:
            m.clock.clock.sec, m.clock.clock.nanosec = divmod(int(stamp), cv.NS_PER_S)
            self.pub_clock.publish(m.clock)
        # serialized directly (flexarm_msgs_py.cdr): no message objects per sample
        self.pub_joints.publish(cv.joint_state_bytes(m.joint_names, stamp, s.position,
                                                     s.velocity, s.effort))
        self.pub_strain.publish(cv.joint_state_bytes(m.gauge_names, stamp, s.strain))
        # a write costs ≈ 30 µs even with no reader; tip_accel often has none (strain feedback)
        if self.pub_accel is not None and self.pub_accel.get_subscription_count() > 0:
            self.pub_accel.publish(encode_imu(stamp, m.accel_frame, s.accel, m.accel_variance))
        if resend:
            return
        wall = time.monotonic()
        if self.mode == 'realtime':
            self.deadlines.published(stamp, wall)
        self.rtf.add(wall, s.t)
        if self.pub_tf is not None and self._tf_gate.due(s.stamp_ns) and (
                self.pub_tf.get_subscription_count() > 0 or
                self.pub_full.get_subscription_count() > 0):   # computed only for a reader
            self._publish_frames(stamp)
        if self._marker_gate is not None and self._marker_gate.due(wall) and \
                self.pub_markers.get_subscription_count() > 0:   # built only for a viewer
            lines = self.plant.arm_polylines(self.settings.marker_exaggeration)
            self.pub_markers.publish(cv.make_arm_markers(stamp, self.settings.world_frame,
                                                         lines))
        self._watch_events()

    def _publish_frames(self, stamp: int) -> None:
        """/tf and joint_states_full of the plant's current state (that of sample t_k):
        computed only here, at tf_rate."""
        self.pub_tf.publish(cv.tf_message_bytes(stamp, moving_frames(
            self.plant, self.settings.frame_prefix)))
        _, q, v = self.plant.description_joint_state()
        self.pub_full.publish(cv.joint_state_bytes(self._full_names, stamp, q, v))

    def _watch_events(self) -> None:
        loop = self.loop
        if loop.stale_events != self._stale_seen:
            self._stale_seen = loop.stale_events
            self._event(f'motor_effort stale (older than {loop.config.command_timeout:g} s): '
                        f'{loop.config.stale_behavior}')

    def _event(self, text: str) -> None:
        self._events.append(text)
        self.warn_throttled('event', text)
        if self._event_gate.due(time.monotonic()):
            self._status(force=True)

    def periodic_status(self) -> None:
        self._quiet(self._status)(True)

    def _status(self, force: bool = False) -> None:
        loop = self.loop
        events, self._events = self._events, []
        values = {
            'clock_mode': self.mode, 'robot': self.plant.name, 't_sim': f'{loop.t:.6f}',
            'real_time_factor': f'{self.rtf.value():.3f}', 'samples': loop.k,
            'internal_steps': loop.internal_steps, 'stale': str(loop.stale).lower(),
            'stale_events': loop.stale_events,
            'dropped_commands': loop.dropped + self.malformed_commands,
            'rejected_disturbances': self.bad_disturbances,
            'disturbances': loop.pulses.count,
        }
        if self.mode == 'lockstep':
            values.update(lockstep_misses=self.gate.misses, lockstep_resends=self.gate.resends,
                          lockstep_waiting_for=','.join(self.gate.missing()))
        if self.mode == 'realtime':
            values.update(overruns=self.pacer.overruns, skipped_samples=self.pacer.skipped,
                          sim_lag_s=f'{self.pacer.lag():.3f}')
            values.update(self.deadlines.values())
        if self.cmd_gate is not None:
            g = self.cmd_gate
            values.update(command_waits=g.waits, command_wait_s=f'{g.waited_s:.3f}',
                          commands_absent=str(g.absent).lower())
        if self.pzt_gate is not None:
            g = self.pzt_gate
            values.update(pzt_waits=g.waits, pzt_wait_s=f'{g.waited_s:.3f}',
                          pzt_absent=str(g.absent).lower())
        waiting = [] if self._started or self.mode == 'lockstep' else self._start_blockers()
        if waiting:
            values['waiting_for'] = ', '.join(waiting)
        level = Level.WARN if loop.stale or events else Level.OK
        message = '; '.join(events[-3:]) if events else (
            'stale commands: braking' if loop.stale else
            f'holding t = 0 for {values["waiting_for"]}' if waiting else 'running')
        self.publish_status(self.stamp_base_ns + loop.t_ns, level, message, values,
                            self.plant.name)


class _SampleMessages:
    """What every sample's messages share: names, the IMU frame and variance, and the /clock
    message (refilled per sample)."""

    def __init__(self, joints, gauges, accel_frame: str, accel_variance: float) -> None:
        self.joint_names = tuple(joints)
        self.gauge_names = tuple(gauges)
        self.accel_frame = accel_frame or 'tip_accel'
        self.accel_variance = float(accel_variance)
        self.clock = cv.make_clock(0)


def _build(robot: str, seed: int):
    try:
        return build_plant(robot, seed)
    except ConfigError:
        raise
    except (FlexarmError, ValueError, KeyError, TypeError) as err:
        raise ConfigError(f'robot {robot!r}: {err}'.splitlines()[0]) from None


def main(argv: list[str] | None = None) -> int:
    return run_node(PlantSim, 'plant_sim', argv)


if __name__ == '__main__':
    sys.exit(main())
