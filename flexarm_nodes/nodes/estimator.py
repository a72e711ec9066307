"""estimator node: tip_accel / strain + joint_states + applied inputs → estimate (DESIGN §4).

Thin wrapper around :class:`flexarm_nodes.estimation.estimator.ModalEstimator` (seed 001's
Kalman filter with random-walk disturbance states, generalised). Event-driven: step k runs
when the measurements stamped t_k (strain and/or tip_accel, as configured), joint_states(t_k)
and — with `lockstep` on a robot with PZTs — pzt_voltage(t_{k−1}) have arrived; `estimate` is
published stamped t_k (modal coordinates then disturbances). The normalised innovation
squared is monitored over a window and reported on `status` (WARN when outside its χ²
bounds). With `relinearize_threshold` > 0 the model is rebuilt at the present configuration
whenever the joints have moved that far from the last linearisation (tudora3).
"""
from __future__ import annotations

import sys

import numpy as np
from rclpy.node import Node

from flexarm_msgs_py.convert import (
    estimate_bytes,
    read_imu_accel,
    read_joint_field,
    stamp_to_ns,
)
from flexarm_msgs_py.errors import ContractError
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_msgs_py.values import Level
from flexarm_nodes.control.inputs import InputCounters, StampGate
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.estimation.errors import EstimationError, EstimatorConfigError
from flexarm_nodes.estimation.estimator import ModalEstimator
from flexarm_nodes.nodes.cascade_common import StatusPublisher, load_robot, warn_throttled
from flexarm_nodes.nodes.estimator_params import filter_params, model_params, settings_from
from flexarm_nodes.nodes.params import ParamSpec, declare_all, thread_priority_param
from flexarm_nodes.nodes.streams import subscribe_stream
from flexarm_nodes.runtime.node_main import run_node

NS = 1_000_000_000


def estimator_params() -> tuple[ParamSpec, ...]:
    return (
        ParamSpec('robot', 'fem_link', 'shipped robot name or robot YAML path',
                  read_only=True),
        *model_params(),
        *filter_params(),
        ParamSpec('nis_window', 500, 'samples in the NIS consistency window', '', 10, 100000,
                  read_only=True),
        ParamSpec('relinearize_threshold', 0.0, 'rebuild the model when the joints moved '
                  'this far from the last linearisation (0 = never)', 'rad', 0.0, 10.0),
        ParamSpec('lockstep', False, 'wait for all inputs of step k (incl. pzt_voltage of '
                  'step k−1) before computing it', read_only=True),
        ParamSpec('status_period', 0.5, 'periodic status interval (wall time)', 's', 0.05,
                  60.0, read_only=True),
        thread_priority_param(),
    )


class EstimatorNode(Node):
    """The estimator node (module docstring)."""

    def __init__(self, parameter_overrides=None) -> None:
        super().__init__('estimator', parameter_overrides=parameter_overrides or [])
        self.p = declare_all(self, estimator_params(), self._on_change)
        self.robot = load_robot(self.p['robot'])
        try:
            self.est = ModalEstimator(self.robot.lm, settings_from(self.p))
        except (EstimatorConfigError, EstimationError) as err:
            raise ConfigError(str(err)) from None
        self.est.kf.nis = type(self.est.kf.nis)(self.est.kf.ny, self.p['nis_window'])
        self.q_lin = np.asarray(self.robot.lm.q, dtype=float)
        self.counters = InputCounters()
        self.gate = StampGate()
        self.meas: dict[str, tuple[int, np.ndarray]] = {}
        self.js: tuple[int, np.ndarray, np.ndarray, np.ndarray] | None = None
        self.v_prev: tuple[int, np.ndarray] | None = None
        self.pzt = np.zeros(len(self.robot.pzt_names))
        self.pzt_stamp = -1
        self.done_ns = -1
        self.period_ns = int(round(self.p['sensor_period'] * NS))
        self.steps = 0
        self.last_msg = None
        self.resends = 0
        self.relinearizations = 0
        self.now_ns = 0
        self.need_strain = bool(self.est.strain_rows)
        self.need_accel = bool(self.est.accel_axes)
        q = topic_qos
        self.pub = self.create_publisher(topic('estimate').msg_class(), topic('estimate').name,
                                         q('estimate'))
        self.status = StatusPublisher(self, 'estimator')
        subs = [('joint_states', self._on_joint_states)]
        if self.need_strain:
            subs.append(('strain', self._on_strain))
        if self.need_accel:
            subs.append(('tip_accel', self._on_accel))
        if self.robot.pzt_names:
            subs.append(('pzt_voltage', self._on_pzt))
        for key, cb in subs:
            subscribe_stream(self, key, cb, self._bad)
        self.create_timer(self.p['status_period'], self._publish_status)

    def _on_change(self, changed: dict) -> None:
        self.p = {**self.p, **changed}

    def _bad(self, name: str, err: Exception) -> None:
        key = self.counters.bad(name, err)
        warn_throttled(self, f'ignored {name} message ({key}): {err}')

    # ------------------------------------------------------------ inputs
    def _on_strain(self, msg) -> None:
        try:
            y = read_joint_field(msg, 'position', self.robot.gauge_names, what='strain.position')
        except ContractError as err:
            self._bad('strain', err)
            return
        self.counters.ok('strain')
        self._measurement('strain', stamp_to_ns(msg.header.stamp), y)

    def _on_accel(self, msg) -> None:
        try:
            a = read_imu_accel(msg)
        except ContractError as err:
            self._bad('tip_accel', err)
            return
        self.counters.ok('tip_accel')
        self._measurement('tip_accel', stamp_to_ns(msg.header.stamp), a)

    def _on_joint_states(self, msg) -> None:
        try:
            names = self.robot.joint_names
            q = read_joint_field(msg, 'position', names, what='joint_states.position')
            v = read_joint_field(msg, 'velocity', names, what='joint_states.velocity')
            tau = read_joint_field(msg, 'effort', names, what='joint_states.effort')
        except ContractError as err:
            self._bad('joint_states', err)
            return
        stamp = stamp_to_ns(msg.header.stamp)
        self.js = (stamp, q, v, tau)
        self.gate.arrived('joint_states', stamp)
        self._try_step()

    def _on_pzt(self, msg) -> None:
        try:
            v = read_joint_field(msg, 'effort', self.robot.pzt_names, what='pzt_voltage.effort')
        except ContractError as err:
            self._bad('pzt_voltage', err)
            return
        stamp = stamp_to_ns(msg.header.stamp)
        if stamp >= self.pzt_stamp:
            self.pzt, self.pzt_stamp = v, stamp
        self.gate.arrived('pzt_voltage', stamp)
        self._try_step()

    def _measurement(self, key: str, stamp: int, value: np.ndarray) -> None:
        again = key in self.meas and self.meas[key][0] == stamp
        self.meas[key] = (stamp, value)
        self.gate.arrived(key, stamp)
        self.now_ns = max(self.now_ns, stamp)
        self._try_step(resend=again)

    # ------------------------------------------------------------ step
    def _try_step(self, resend: bool = False) -> None:
        keys = [k for k, need in (('strain', self.need_strain), ('tip_accel', self.need_accel))
                if need]
        if not keys or any(k not in self.meas for k in keys):
            return
        stamp = self.meas[keys[0]][0]
        if any(self.meas[k][0] != stamp for k in keys):
            return
        if stamp <= self.done_ns:
            # a lockstep resend of a step already computed: answer it again, never re-step
            if stamp == self.done_ns and self.last_msg is not None and resend:
                self.pub.publish(self.last_msg)
                self.resends += 1
            return
        needs = [('joint_states', stamp)]
        if self.p['lockstep'] and self.robot.pzt_names and stamp >= self.period_ns:
            needs.append(('pzt_voltage', stamp - self.period_ns))
        if not self.gate.ready(needs):
            return
        self.done_ns = stamp
        _, q, v, tau = self.js
        a = None
        if self.v_prev is not None and stamp > self.v_prev[0]:
            a = (v - self.v_prev[1]) / ((stamp - self.v_prev[0]) / NS)
        self.v_prev = (stamp, v)
        self._maybe_relinearize(q)
        est = self.est.step(self.meas['strain'][1] if self.need_strain else None,
                            self.meas['tip_accel'][1] if self.need_accel else None,
                            joint_torque=tau, joint_accel=a,
                            pzt=self.pzt if self.robot.pzt_names else None)
        m = self.est.n_modes
        if not (np.all(np.isfinite(est.x)) and np.all(np.isfinite(est.f))):
            self.get_logger().error('estimate became non-finite; filter reset')
            self.est.reset()
            return
        nf = len(self.est.dist_names)
        self.last_msg = estimate_bytes(stamp, self.est.mode_names, self.est.dist_names,
                                       est.x[:m], est.x[m:], est.f[:nf])
        self.pub.publish(self.last_msg)
        self.steps += 1

    def _maybe_relinearize(self, q: np.ndarray) -> None:
        thr = self.p['relinearize_threshold']
        if thr <= 0 or np.max(np.abs(q - self.q_lin)) < thr:
            return
        self.est.relinearize(self.robot.plant.linearize(q))
        self.q_lin = q.copy()
        self.relinearizations += 1

    def _publish_status(self) -> None:
        s = self.est.kf.nis.summary()
        ignored = self.counters.total_ignored()
        level = Level.OK if s.consistent and not ignored else Level.WARN
        vals = {'steps': self.steps, 'resends_answered': self.resends, 'nis_mean': f'{s.mean:.4g}',
                'nis_bounds': f'[{s.low:.4g}, {s.high:.4g}]', 'nis_samples': s.samples,
                'nis_consistent': s.consistent, 'relinearizations': self.relinearizations,
                'ignored_total': ignored, 'measurements': ','.join(
                    self.est.dm.model.output_names)}
        vals.update(self.counters.values())
        msg = 'running' if s.consistent else 'innovation inconsistent with the noise model'
        self.status.publish(self.now_ns, level, msg, vals)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: EstimatorNode(parameter_overrides), 'estimator', argv)


if __name__ == '__main__':
    sys.exit(main())
