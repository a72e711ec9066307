"""estimator node: tip_accel / strain + joint_states + applied inputs → estimate.

Thin wrapper around :class:`flexarm_nodes.estimation.estimator.ModalEstimator` ([DelayKF]'s
Kalman filter with random-walk disturbance states, generalised; docs/architecture.md,
Algorithms). Event-driven: step k runs when the measurements stamped t_k (strain and/or
tip_accel, as configured), joint_states(t_k) and — with `lockstep` on a robot with PZTs —
pzt_voltage(t_{k−1}) have arrived; `estimate` is published stamped t_k (modal coordinates
then disturbances). The normalised innovation squared is monitored over a window and reported
on `status` (WARN when outside its χ² bounds). With `relinearize_threshold` > 0 the model is
rebuilt at the present configuration whenever the joints have moved that far from the last
linearisation (tudora3).
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, field

import numpy as np

from flexarm_msgs_py.convert import (
    NS_PER_S,
    estimate_bytes,
    read_imu_accel,
    read_joint_field,
    stamp_to_ns,
)
from flexarm_msgs_py.errors import ContractError
from flexarm_msgs_py.values import Level
from flexarm_nodes.control.inputs import StampGate
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.estimation.errors import EstimationError, EstimatorConfigError
from flexarm_nodes.estimation.estimator import EstimatorSettings, ModalEstimator
from flexarm_nodes.nodes.base import FlexarmNode, LockstepSettings, RobotSettings, StatusSettings
from flexarm_nodes.nodes.cascade_common import load_robot
from flexarm_nodes.parameters import param
from flexarm_nodes.runtime.node_main import run_node


@dataclass(frozen=True)
class EstimatorNodeSettings(StatusSettings, LockstepSettings, RobotSettings):
    """The estimator's own parameters (the filter's are EstimatorSettings). With `lockstep`
    it also waits for pzt_voltage of step k−1."""

    relinearize_threshold: float = field(default=0.0, metadata=param(
        'rebuild the model when the joints moved this far from the last linearisation '
        '(0 = never)', 'rad', low=0.0, high=10.0))


class EstimatorNode(FlexarmNode):
    """The estimator node (module docstring)."""

    node_settings = EstimatorNodeSettings
    core_settings = (EstimatorSettings,)
    watched_inputs = ('joint_states',)

    def __init__(self, parameter_overrides=None, **node_kwargs) -> None:
        super().__init__('estimator', parameter_overrides, **node_kwargs)
        self.robot = load_robot(self.settings.robot)
        try:
            self.est = ModalEstimator(self.robot.lm, self.config[EstimatorSettings])
        except (EstimatorConfigError, EstimationError) as err:
            raise ConfigError(str(err)) from None
        self.q_lin = np.asarray(self.robot.lm.q, dtype=float)
        self.gate = StampGate()
        self.meas: dict[str, tuple[int, np.ndarray]] = {}
        self.js: tuple[int, np.ndarray, np.ndarray, np.ndarray] | None = None
        self.v_prev: tuple[int, np.ndarray] | None = None
        self.pzt = np.zeros(len(self.robot.pzt_names))
        self.pzt_stamp = -1
        self.period_ns = int(round(self.est.settings.dt * NS_PER_S))
        self.steps = 0
        self.relinearizations = 0
        self.now_ns = 0
        self.need_strain = bool(self.est.strain_rows)
        self.need_accel = bool(self.est.accel_axes)
        self.pub = self.publisher('estimate')
        subs = [('joint_states', self._on_joint_states)]
        if self.need_strain:
            subs.append(('strain', self._on_strain))
        if self.need_accel:
            subs.append(('tip_accel', self._on_accel))
        if self.robot.pzt_names:
            subs.append(('pzt_voltage', self._on_pzt))
        for key, cb in subs:
            self.subscribe(key, cb)

    # ------------------------------------------------------------ inputs
    def _on_strain(self, msg) -> None:
        try:
            y = read_joint_field(msg, 'position', self.robot.gauge_names, what='strain.position')
        except ContractError as err:
            self.reject('strain', err)
            return
        self.counters.ok('strain')
        self._measurement('strain', stamp_to_ns(msg.header.stamp), y)

    def _on_accel(self, msg) -> None:
        try:
            a = read_imu_accel(msg)
        except ContractError as err:
            self.reject('tip_accel', err)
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
            self.reject('joint_states', err)
            return
        stamp = stamp_to_ns(msg.header.stamp)
        self.js = (stamp, q, v, tau)
        self.gate.arrived('joint_states', stamp)
        self._try_step()

    def _on_pzt(self, msg) -> None:
        try:
            v = read_joint_field(msg, 'effort', self.robot.pzt_names, what='pzt_voltage.effort')
        except ContractError as err:
            self.reject('pzt_voltage', err)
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
        if self.answers.done(stamp):
            if resend:        # a measurement resent: answer it again, never re-step
                self.answers.answer(stamp)
            return
        needs = [('joint_states', stamp)]
        if self.settings.lockstep and self.robot.pzt_names and stamp >= self.period_ns:
            needs.append(('pzt_voltage', stamp - self.period_ns))
        if not self.gate.ready(needs):
            return
        _, q, v, tau = self.js
        a = None
        if self.v_prev is not None and stamp > self.v_prev[0]:
            a = (v - self.v_prev[1]) / ((stamp - self.v_prev[0]) / NS_PER_S)
        self.v_prev = (stamp, v)
        self._maybe_relinearize(q)
        est = self.est.step(self.meas['strain'][1] if self.need_strain else None,
                            self.meas['tip_accel'][1] if self.need_accel else None,
                            joint_torque=tau, joint_accel=a,
                            pzt=self.pzt if self.robot.pzt_names else None)
        m = self.est.n_modes
        if not (np.all(np.isfinite(est.x)) and np.all(np.isfinite(est.f))):
            self.nonfinite_outputs += 1
            self.events.append('estimate became non-finite; filter reset')
            self.get_logger().error('estimate became non-finite; filter reset')
            self.est.reset()
            self.answers.publish(stamp, [])       # nothing to answer a resend with
            return
        nf = len(self.est.dist_names)
        self.answers.publish(stamp, [(self.pub, estimate_bytes(
            stamp, self.est.mode_names, self.est.dist_names, est.x[:m], est.x[m:],
            est.f[:nf]))])
        self.steps += 1

    def _maybe_relinearize(self, q: np.ndarray) -> None:
        thr = self.settings.relinearize_threshold
        if thr <= 0 or np.max(np.abs(q - self.q_lin)) < thr:
            return
        self.est.relinearize(self.robot.plant.linearize(q))
        self.q_lin = q.copy()
        self.relinearizations += 1

    def periodic_status(self) -> None:
        s = self.est.kf.nis.summary()
        level = Level.OK if s.consistent and self.inputs_level() is Level.OK else Level.WARN
        vals = {'steps': self.steps, 'nis_mean': f'{s.mean:.4g}',
                'nis_bounds': f'[{s.low:.4g}, {s.high:.4g}]', 'nis_samples': s.samples,
                'nis_consistent': s.consistent, 'relinearizations': self.relinearizations,
                'measurements': ','.join(self.est.dm.model.output_names),
                **self.input_values()}
        msg = 'running' if s.consistent else 'innovation inconsistent with the noise model'
        self.publish_status(self.now_ns, level, msg, vals)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: EstimatorNode(parameter_overrides), 'estimator', argv)


if __name__ == '__main__':
    sys.exit(main())
