"""vibration_damping node: strain / estimate → damping_velocity and/or pzt_voltage.

Thin wrapper around the laws in :mod:`flexarm_nodes.control` (`off`, `strain_feedback`,
`pzt_velocity`, `lqr_hybrid`; docs/architecture.md, Algorithms). Event-driven: strain(t_k)
triggers strain_feedback / pzt_velocity / off, estimate(t_k) triggers lqr_hybrid; outputs are
stamped t_k. damping_velocity (ξ, all joints) is always published, zero when the law does not
drive the joints, so a velocity controller waiting for it in lockstep never stalls;
pzt_voltage is published when the robot has PZTs. Gains, cutoffs and weights change at
runtime (validated; a rejected value returns its reason). Non-finite or malformed inputs are
ignored and counted on `status`.
"""
from __future__ import annotations

import sys
from dataclasses import dataclass, replace

import numpy as np

from flexarm_msgs_py.convert import (
    NS_PER_S,
    joint_state_bytes,
    read_estimate,
    read_joint_field,
    stamp_to_ns,
)
from flexarm_msgs_py.errors import ContractError
from flexarm_nodes.control.cascade import LawSettings, build_law
from flexarm_nodes.control.configuration_model import static_strain_model, strain_coupling_model
from flexarm_nodes.control.damping import DampingInput
from flexarm_nodes.control.errors import ControlConfigError, DesignError
from flexarm_nodes.control.strain_feedback import StrainFeedback
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.estimation.errors import EstimationError
from flexarm_nodes.estimation.estimator import EstimatorSettings
from flexarm_nodes.nodes.base import FlexarmNode, RobotSettings, StatusSettings
from flexarm_nodes.nodes.cascade_common import load_robot
from flexarm_nodes.runtime.node_main import run_node


@dataclass(frozen=True)
class DampingNodeSettings(StatusSettings, RobotSettings):
    """vibration_damping's own parameters (the law's are LawSettings; lqr_hybrid designs on
    the estimator's model, so the estimator's model settings are declared here too)."""


class VibrationDampingNode(FlexarmNode):
    """The vibration_damping node (module docstring)."""

    node_settings = DampingNodeSettings
    core_settings = (LawSettings, (EstimatorSettings, 'model'))
    watched_inputs = ('strain',)

    def __init__(self, parameter_overrides=None, **node_kwargs) -> None:
        super().__init__('vibration_damping', parameter_overrides, **node_kwargs)
        self.robot = load_robot(self.settings.robot)
        self.q: np.ndarray | None = None    # latest joint positions (static strain model)
        self._js_read = None
        self.law = self._build(self.config)
        self.steps = 0
        self.now_ns = 0
        self.prev_ns: int | None = None
        self.xi_pub = self.publisher('damping_velocity')
        self.pzt_pub = self.publisher('pzt_voltage') if self.robot.pzt_names else None
        for key, cb in (('strain', self._on_strain), ('estimate', self._on_estimate)):
            # samples of the input the present law does not read are dropped undecoded
            self.subscribe(key, cb, wanted=lambda key=key: self.law.trigger == key)
        # q only for the static strain model: the newest sample, taken at each strain sample
        self._js = self.polled('joint_states')

    def _build(self, config):
        s = replace(config[LawSettings], estimator=config[EstimatorSettings])
        try:
            return build_law(s, self.robot.lm, len(self.robot.gauge_names),
                             static_strain_model(self.robot.plant),
                             strain_coupling_model(self.robot.plant))
        except (ControlConfigError, DesignError, EstimationError) as err:
            raise ConfigError(str(err)) from None

    def apply_settings(self, new, changed) -> None:
        self.law = self._build(new)     # ConfigError (a ValueError) → rejected with its reason

    # ------------------------------------------------------------ inputs
    def _dt(self, stamp: int) -> float:
        dt = self.config[EstimatorSettings].dt if self.prev_ns is None or \
            stamp <= self.prev_ns else (stamp - self.prev_ns) / NS_PER_S
        self.prev_ns = stamp
        return dt

    def _joints(self) -> np.ndarray | None:
        """The newest joint positions (static strain model, gain schedule), or the last good
        ones."""
        law = self.law
        if not (isinstance(law, StrainFeedback) and law.needs_joints):
            return self.q
        js = self.poll(self._js)
        if js.data is not None and js.data is not self._js_read:
            self._js_read = js.data
            try:
                self.q = read_joint_field(js.latest(), 'position', self.robot.joint_names,
                                          what='joint_states.position')
            except ContractError as err:
                self.reject('joint_states', err)
        return self.q

    def _on_strain(self, msg) -> None:
        # only called while the present law triggers on strain (subscribe's `wanted`)
        try:
            strain = read_joint_field(msg, 'position', self.robot.gauge_names,
                                      what='strain.position')
        except ContractError as err:
            self.reject('strain', err)
            return
        self.counters.ok('strain')
        self._run(stamp_to_ns(msg.header.stamp),
                  DampingInput(strain=strain, joints=self._joints()))

    def _on_estimate(self, msg) -> None:
        # only called while the present law triggers on estimate (subscribe's `wanted`)
        law = self.law
        try:
            modes = law.dm.model.mode_names
            dists = tuple(d for d in law.dm.model.dist_names if d in msg.name)
            pos, vel, dist = read_estimate(msg, modes, dists)
        except ContractError as err:
            self.reject('estimate', err)
            return
        self.counters.ok('estimate')
        self._run(stamp_to_ns(msg.header.stamp),
                  DampingInput(modal_state=np.concatenate([pos, vel]), disturbance=dist))

    def _run(self, stamp: int, inp: DampingInput) -> None:
        if self.answers.answer(stamp):
            return
        self.now_ns = max(self.now_ns, stamp)
        out = self.law.step(stamp / NS_PER_S, self._dt(stamp), inp)
        zero_xi = np.zeros(len(self.robot.joint_names))
        xi = self.finite_or(out.xi, zero_xi, 'ξ') if self.law.uses_xi and out.xi.size \
            else zero_xi
        outputs = [(self.xi_pub, joint_state_bytes(self.robot.joint_names, stamp,
                                                   velocity=xi))]
        if self.pzt_pub is not None:
            zero_v = np.zeros(len(self.robot.pzt_names))
            v = self.finite_or(out.pzt, zero_v, 'V') if self.law.uses_pzt and out.pzt.size \
                else zero_v
            outputs.append((self.pzt_pub, joint_state_bytes(self.robot.pzt_names, stamp,
                                                            effort=v)))
        self.answers.publish(stamp, outputs)
        self.steps += 1

    def periodic_status(self) -> None:
        vals = {'law': self.config[LawSettings].law, 'steps': self.steps,
                'pzt_saturated_steps': self.law.saturated_steps,
                **self.input_values()}
        self.publish_status(self.now_ns, self.inputs_level(), 'running', vals)


def main(argv: list[str] | None = None, parameter_overrides=None) -> int:
    return run_node(lambda: VibrationDampingNode(parameter_overrides), 'vibration_damping',
                    argv)


if __name__ == '__main__':
    sys.exit(main())
