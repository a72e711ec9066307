"""vibration_damping node: strain / estimate → damping_velocity and/or pzt_voltage (DESIGN §4).

Thin wrapper around the laws in :mod:`flexarm_nodes.control` (`off`, `strain_feedback`,
`pzt_velocity`, `lqr_hybrid`). Event-driven: strain(t_k) triggers strain_feedback / pzt_velocity
/ off, estimate(t_k) triggers lqr_hybrid; outputs are stamped t_k. damping_velocity (ξ, all
joints) is always published, zero when the law does not drive the joints, so a velocity
controller waiting for it in lockstep never stalls; pzt_voltage is published when the robot
has PZTs. Gains, cutoffs and weights change at runtime (validated; a rejected value returns
its reason). Non-finite or malformed inputs are ignored and counted on `status`.
"""
from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node

from flexarm_msgs_py.convert import joint_state_bytes, read_estimate, read_joint_field, stamp_to_ns
from flexarm_msgs_py.errors import ContractError
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level
from flexarm_nodes.control.cascade import LawSettings, build_law
from flexarm_nodes.control.damping import LAWS, DampingInput
from flexarm_nodes.control.errors import ControlConfigError, DesignError
from flexarm_nodes.control.inputs import InputCounters
from flexarm_nodes.control.lqr import COSTS
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.estimation.errors import EstimationError
from flexarm_nodes.nodes.cascade_common import StatusPublisher, load_robot, warn_throttled
from flexarm_nodes.nodes.estimator_params import model_params, settings_from
from flexarm_nodes.nodes.params import ParamSpec, declare_all, thread_priority_param
from flexarm_nodes.nodes.streams import subscribe_stream
from flexarm_nodes.runtime.node_main import run_node

NS = 1_000_000_000


def _finite_list(v) -> str | None:
    return None if all(np.isfinite(x) for x in v) else 'entries must be finite'


def damping_params() -> tuple[ParamSpec, ...]:
    return (
        ParamSpec('robot', 'piezo_link', 'shipped robot name or robot YAML path',
                  read_only=True),
        ParamSpec('law', 'off', 'damping law', choices=LAWS),
        ParamSpec('strain_gains', [], 'strain_feedback gains k_ji, row-major n_joints x '
                  'n_gauges (empty = zeros)', 'rad/s/µε', check=_finite_list,
                  array_type='double'),
        ParamSpec('highpass_hz', 0.2, 'strain_feedback high-pass cutoff (removes the static '
                  'strain offset)', 'Hz', 0.0, 50.0),
        ParamSpec('pzt_gains', [], 'pzt_velocity gains k, row-major n_pzt x n_gauges '
                  '(V = −k·strain rate; empty = zeros)', 'V·s/µε', check=_finite_list,
                  array_type='double'),
        ParamSpec('derivative_cutoff_hz', 200.0, 'pzt_velocity differentiator cutoff', 'Hz',
                  0.1, 1e4),
        ParamSpec('voltage_limit', 150.0, 'PZT voltage saturation', 'V', 0.1, 1e4),
        ParamSpec('lqr_q0', 1e8, 'lqr_hybrid state weight Q = Q0·I', '', 1e-12, 1e16),
        ParamSpec('lqr_r', 1.0, 'lqr_hybrid input weight R = r·I', '1/V²', 1e-12, 1e12),
        ParamSpec('lqr_delay_steps', 0, 'lqr_hybrid input delay h (design on the delay-free '
                  'model)', 'samples', 0, 100, read_only=True),
        ParamSpec('lqr_apply_delay', True, 'hold computed voltages h samples before '
                  'publishing (false: the plant has the delay)', read_only=True),
        ParamSpec('lqr_cost', 'delay_free', 'lqr_hybrid with a delay: Q weights the '
                  'delay-free state z (delay_free) or the predicted state x(k+h) = Φ^h z '
                  '(predicted)', choices=COSTS),
        ParamSpec('feedforward', True, 'lqr_hybrid Moore–Penrose disturbance feed-forward'),
        ParamSpec('status_period', 0.5, 'periodic status interval (wall time)', 's', 0.05,
                  60.0, read_only=True),
        thread_priority_param(),
        *model_params(),
    )


class VibrationDampingNode(Node):
    """The vibration_damping node (module docstring)."""

    def __init__(self, parameter_overrides=None) -> None:
        super().__init__('vibration_damping', parameter_overrides=parameter_overrides or [])
        self.p = declare_all(self, damping_params(), self._on_change)
        self.robot = load_robot(self.p['robot'])
        self.law = self._build(self.p)
        self.counters = InputCounters()
        self.steps = 0
        self.now_ns = 0
        self.prev_ns: int | None = None
        self.last_msgs: list = []
        self.resends = 0
        self.events: list[str] = []
        q = topic_qos
        self.xi_pub = self.create_publisher(topic('damping_velocity').msg_class(),
                                            topic('damping_velocity').name,
                                            q('damping_velocity'))
        self.pzt_pub = None
        if self.robot.pzt_names:
            self.pzt_pub = self.create_publisher(topic('pzt_voltage').msg_class(),
                                                 topic('pzt_voltage').name, q('pzt_voltage'))
        self.status = StatusPublisher(self, 'vibration_damping')
        for key, cb in (('strain', self._on_strain), ('estimate', self._on_estimate)):
            # samples of the input the present law does not read are dropped undecoded
            subscribe_stream(self, key, cb, self._bad,
                             wanted=lambda key=key: self.law.trigger == key)
        self.create_timer(self.p['status_period'], self._publish_status)

    def _settings(self, p) -> LawSettings:
        return LawSettings(law=p['law'], strain_gains=tuple(p['strain_gains']),
                           highpass_hz=p['highpass_hz'], pzt_gains=tuple(p['pzt_gains']),
                           derivative_cutoff_hz=p['derivative_cutoff_hz'],
                           voltage_limit=p['voltage_limit'], lqr_q0=p['lqr_q0'],
                           lqr_r=p['lqr_r'], lqr_delay_steps=p['lqr_delay_steps'],
                           lqr_apply_delay=p['lqr_apply_delay'], lqr_cost=p['lqr_cost'],
                           feedforward=p['feedforward'],
                           estimator=settings_from(p))

    def _build(self, p):
        try:
            return build_law(self._settings(p), self.robot.lm, len(self.robot.gauge_names))
        except (ControlConfigError, DesignError, EstimationError) as err:
            raise ConfigError(str(err)) from None

    def _on_change(self, changed: dict) -> None:
        p = {**self.p, **changed}
        law = self._build(p)     # ConfigError (a ValueError) → rejected with its reason
        self.p = p
        self.law = law
        self.events.append('law ' + p['law'] + ' (changed: ' + ', '.join(sorted(changed)) + ')')

    # ------------------------------------------------------------ inputs
    def _bad(self, name: str, err: Exception) -> None:
        key = self.counters.bad(name, err)
        warn_throttled(self, f'ignored {name} message ({key}): {err}')

    def _dt(self, stamp: int) -> float:
        dt = self.p['sensor_period'] if self.prev_ns is None or stamp <= self.prev_ns \
            else (stamp - self.prev_ns) / NS
        self.prev_ns = stamp
        return dt

    def _on_strain(self, msg) -> None:
        # only called while the present law triggers on strain (subscribe_stream's `wanted`)
        try:
            strain = read_joint_field(msg, 'position', self.robot.gauge_names,
                                      what='strain.position')
        except ContractError as err:
            self._bad('strain', err)
            return
        self.counters.ok('strain')
        stamp = stamp_to_ns(msg.header.stamp)
        self._run(stamp, DampingInput(strain=strain))

    def _on_estimate(self, msg) -> None:
        # only called while the present law triggers on estimate (subscribe_stream's `wanted`)
        law = self.law
        try:
            modes = law.dm.model.mode_names
            dists = tuple(d for d in law.dm.model.dist_names if d in msg.name)
            pos, vel, dist = read_estimate(msg, modes, dists)
        except ContractError as err:
            self._bad('estimate', err)
            return
        self.counters.ok('estimate')
        stamp = stamp_to_ns(msg.header.stamp)
        self._run(stamp, DampingInput(modal_state=np.concatenate([pos, vel]),
                                      disturbance=dist))

    def _run(self, stamp: int, inp: DampingInput) -> None:
        if self.prev_ns is not None and stamp <= self.prev_ns:
            # a lockstep resend of a step already computed: answer it again, never re-step
            if stamp == self.prev_ns:
                for pub, msg in self.last_msgs:
                    pub.publish(msg)
            self.resends += 1
            return
        self.now_ns = max(self.now_ns, stamp)
        out = self.law.step(stamp / NS, self._dt(stamp), inp)
        xi = out.xi if self.law.uses_xi and out.xi.size else np.zeros(len(self.robot.joint_names))
        if not np.all(np.isfinite(xi)):
            xi = np.zeros_like(xi)
            self.events.append('non-finite ξ replaced by 0')
        xi_msg = joint_state_bytes(self.robot.joint_names, stamp, velocity=xi)
        self.last_msgs = [(self.xi_pub, xi_msg)]
        self.xi_pub.publish(xi_msg)
        if self.pzt_pub is not None:
            v = out.pzt if self.law.uses_pzt and out.pzt.size else np.zeros(
                len(self.robot.pzt_names))
            if not np.all(np.isfinite(v)):
                v = np.zeros_like(v)
                self.events.append('non-finite V replaced by 0')
            v_msg = joint_state_bytes(self.robot.pzt_names, stamp, effort=v)
            self.last_msgs.append((self.pzt_pub, v_msg))
            self.pzt_pub.publish(v_msg)
        self.steps += 1

    def _publish_status(self) -> None:
        ignored = self.counters.total_ignored()
        vals = {'law': self.p['law'], 'steps': self.steps, 'resends_answered': self.resends,
                'ignored_total': ignored,
                'pzt_saturated_steps': getattr(self.law, 'saturated_steps', 0)}
        vals.update(self.counters.values())
        if self.events:
            vals['last_event'] = self.events[-1]
        self.status.publish(self.now_ns, Level.WARN if ignored else Level.OK, 'running', vals)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: VibrationDampingNode(parameter_overrides), 'vibration_damping',
                    argv)


if __name__ == '__main__':
    sys.exit(main())

