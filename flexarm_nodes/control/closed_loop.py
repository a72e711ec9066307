"""In-process closed loop: a plant (through the sim core's SimLoop: held inputs, internal
steps, seeded sensors) and the cascade cores, stepped at the sensor rate without ROS.

Per sample k (the same order the event-driven nodes follow; docs/architecture.md, Timing and
lockstep protocol):
estimator(y_k, inputs of the last interval) → damping law (strain_k or estimate_k) →
velocity controller (joint_states_k, ξ_k, μ) → torque_k, V_k held over [t_k, t_{k+1}).
Used by `flexarm tune`, the comparison command (`flexarm tune --compare`) and tests.
"""
from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from flexarm_msgs_py.values import Trajectory, Wrench
from flexarm_nodes.control.cascade import (
    LawSettings,
    LimitSettings,
    PiSettings,
    build_controller,
    build_law,
)
from flexarm_nodes.control.configuration_model import static_strain_model, strain_coupling_model
from flexarm_nodes.control.damping import DampingInput
from flexarm_nodes.control.gravity import GravityFeedForward
from flexarm_nodes.estimation.estimator import ModalEstimator
from flexarm_nodes.estimation.modal import modal_coordinates
from flexarm_nodes.models.plant import Capability, Plant
from flexarm_nodes.models.robot_facts import joint_inertia, torque_limits
from flexarm_nodes.sim.config import SimConfig
from flexarm_nodes.sim.loop import SimLoop


@dataclass(frozen=True)
class RunSpec:
    """One closed-loop run.

    duration [s]; sensor_rate [Hz]; q0 [rad]; elastic0 / elastic_velocity0: initial elastic
    state (model order); reference(t) → μ [rad/s] (called every `reference_period` s);
    planner(t, q, v) → μ [rad/s]: a reference computed from the measured joint positions and
    velocities (an MPC in the loop, called every `reference_period` s in place of reference);
    trajectory: executed from t = 0; excitation(t) → extra joint torque [N·m] added to the
    motor command (unknown to the estimator when its torque_input is 'unknown');
    pulses: (start [s], Wrench) disturbance pulses; pi_enabled False: the motor torque is only
    the excitation ([DelayKF]'s torque-driven hub); disturbance_oracle: the damping law is
    given the true excitation(t) in place of the estimated disturbance (separates what the
    estimator costs a feed-forward from what the actuator geometry allows); state_oracle:
    the law is given the plant's true modal state (the full state projected on the model's
    modes, `modal.modal_coordinates`) in place of the estimate (LTI plants with free joints);
    excitation_input: where excitation(t) enters (`disturbance_inputs`): 'joint_torque'
    [N·m] (added to the motor command), 'pzt' [V] (added to the PZT voltage) or 'tip_force'
    [N] (normal to the link at its tip); with 'pzt' or 'tip_force' the joint loop must be
    off and the estimator's torque unknown, and the estimator and law model the disturbance
    where it enters (`disturbance_inputs.design_model`).
    gravity_feedforward: the velocity loop adds the plant's holding torque g(q), as the
    velocity_controller node does (plants with the GRAVITY_TORQUE capability).
    """

    duration: float = 5.0
    sensor_rate: float = 500.0
    q0: tuple[float, ...] | None = None
    elastic0: tuple[float, ...] | None = None
    elastic_velocity0: tuple[float, ...] | None = None
    reference: Callable[[float], np.ndarray] | None = None
    planner: Callable[[float, np.ndarray, np.ndarray], np.ndarray] | None = None
    reference_period: float = 0.05
    trajectory: Trajectory | None = None
    excitation: Callable[[float], np.ndarray] | None = None
    pulses: Sequence[tuple[float, Wrench]] = ()
    pi_enabled: bool = True
    seed: int = 0
    pi: PiSettings = field(default_factory=PiSettings)
    limits: LimitSettings = field(default_factory=LimitSettings)
    law: LawSettings = field(default_factory=LawSettings)
    reference_timeout: float = 0.0
    disturbance_oracle: bool = False
    state_oracle: bool = False
    excitation_input: str = 'joint_torque'
    gravity_feedforward: bool = False


@dataclass(frozen=True)
class RunResult:
    """Sampled signals, one row per sample k (t_k)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    torque: np.ndarray
    strain: np.ndarray
    accel: np.ndarray
    xi: np.ndarray
    pzt: np.ndarray
    disturbance: np.ndarray


def run_closed_loop(plant: Plant, spec: RunSpec) -> RunResult:
    """Run `spec` on `plant` (reset first) and return the sampled signals."""
    if spec.disturbance_oracle and spec.excitation is None:
        raise ValueError('disturbance_oracle needs an excitation: there is no true '
                         'disturbance to give the law')
    where = spec.excitation_input
    tip = where == 'tip_force'
    sim = SimLoop(plant, SimConfig(sensor_rate=spec.sensor_rate, command_timeout=0.0,
                                   seed=spec.seed,
                                   **({'disturbance_duration': 1.0 / spec.sensor_rate}
                                      if tip else {})))
    sim.reset(spec.q0, spec.elastic0, spec.elastic_velocity0)
    T = sim.period
    lm = plant.linearize(spec.q0)
    if where != 'joint_torque':
        lm = _disturbance_design_model(plant, lm, spec)
    n_gauges = len(plant.gauge_names)
    law = build_law(spec.law, lm, n_gauges, static_strain_model(plant),
                    strain_coupling_model(plant))
    estimator = None
    if law.trigger == 'estimate':
        estimator = ModalEstimator(lm, spec.law.estimator)
    true_state = _state_oracle(plant, lm, estimator) if spec.state_oracle else None
    ctl = build_controller(plant.joint_names, joint_inertia(plant), torque_limits(plant),
                           spec.pi, spec.limits, reference_timeout=spec.reference_timeout)
    if spec.gravity_feedforward and Capability.GRAVITY_TORQUE in plant.capabilities:
        ctl.gravity = GravityFeedForward(plant.gravity_torque, plant.n_joints)
    s = sim.sample()
    if spec.trajectory is not None:
        ctl.load_trajectory(spec.trajectory, 0.0, s.position)
    for start, w in spec.pulses:
        sim.disturb(w, start)
    n_steps = int(round(spec.duration / T))
    nj, npzt = plant.n_joints, len(plant.pzt_names)
    rows = {k: [] for k in ('t', 'q', 'v', 'torque', 'strain', 'accel', 'xi', 'pzt', 'f')}
    pzt_prev = np.zeros(npzt)
    v_prev = s.velocity.copy()
    next_ref = 0.0
    for _ in range(n_steps + 1):
        t = s.t
        est = None
        if estimator is not None:
            est = estimator.step(s.strain, s.accel, joint_torque=s.effort,
                                 joint_accel=(s.velocity - v_prev) / T, pzt=pzt_prev)
        dist = None if est is None else est.f
        if spec.disturbance_oracle and spec.excitation is not None:
            dist = np.asarray(spec.excitation(t), dtype=float)
        x_law = None if est is None else est.x
        if true_state is not None:
            x_law = true_state()
        out = law.step(t, T, DampingInput(strain=s.strain, modal_state=x_law,
                                          disturbance=dist, joints=s.position))
        if law.uses_xi:
            ctl.set_damping(t, out.xi)
        if (spec.reference is not None or spec.planner is not None) \
                and t >= next_ref - 1e-9:
            mu = spec.planner(t, s.position, s.velocity) if spec.planner is not None \
                else spec.reference(t)
            ctl.set_reference(t, mu)
            next_ref += spec.reference_period
        lo = ctl.step(t, T, s.position, s.velocity)
        tau = lo.torque if spec.pi_enabled else np.zeros(nj)
        V = out.pzt if law.uses_pzt else np.zeros(npzt)
        V_plant = V
        if spec.excitation is not None:
            d = np.asarray(spec.excitation(t), dtype=float)
            if where == 'joint_torque':
                tau = tau + d
            elif where == 'pzt':
                V_plant = V + d
            else:
                sim.disturb(Wrench(plant.link_name, np.array([0.0, float(d[0]), 0.0]),
                                   np.zeros(3), frame=plant.link_name), t)
        for key, val in (('t', t), ('q', s.position), ('v', s.velocity), ('torque', tau),
                         ('strain', s.strain), ('accel', s.accel), ('xi', lo.v_cmd),
                         ('pzt', V), ('f', np.zeros(0) if est is None else est.f)):
            rows[key].append(val)
        sim.offer_torque(plant.joint_names, tau, t)
        if npzt:
            sim.offer_pzt(plant.pzt_names, V_plant, t)
        pzt_prev = V
        v_prev = s.velocity.copy()
        s = sim.advance(t)
    arr = {k: np.array(v) for k, v in rows.items()}
    return RunResult(arr['t'], arr['q'], arr['v'], arr['torque'], arr['strain'], arr['accel'],
                     arr['xi'], arr['pzt'], arr['f'])


def _disturbance_design_model(plant: Plant, lm, spec: RunSpec):
    """The estimator's and law's model for a disturbance at spec.excitation_input."""
    from flexarm_nodes.control.disturbance_inputs import design_model, disturbance_vector

    b = disturbance_vector(plant, lm, spec.excitation_input)    # ValueError for a bad input
    if spec.law.law != 'lqr_hybrid':
        return lm                                # no law or estimator uses the model
    if spec.pi_enabled or spec.law.estimator.torque_input != 'unknown':
        raise ValueError(f'excitation_input {spec.excitation_input!r} needs pi_enabled=False '
                         "and the estimator's torque_input 'unknown' (the joint column of "
                         'the model then carries the disturbance)')
    return design_model(lm, b)


def _state_oracle(plant: Plant, lm, estimator: ModalEstimator | None
                  ) -> Callable[[], np.ndarray]:
    """x(t_k) of the estimator's modes from the plant's true state (RunSpec.state_oracle)."""
    n = lm.M.shape[0]
    state = plant.state if Capability.LINEAR_STATE in plant.capabilities else None
    if estimator is None or state is None or np.size(state()) != 2 * n \
            or estimator.dm.model.joints != 'free':
        raise ValueError('state_oracle needs a law driven by the estimate (lqr_hybrid, joints '
                         'free) on a plant whose state() has the linear model\'s coordinates')
    model, M = estimator.dm.model, lm.M

    def true_state() -> np.ndarray:
        x = state()
        return modal_coordinates(model, M, x[:n], x[n:])
    return true_state


# ------------------------------------------------------------------ metrics
def settling_time(t: np.ndarray, x: np.ndarray, threshold: float, t_from: float = 0.0
                  ) -> float:
    """Time after t_from at which |x| last exceeds threshold (0 if it never does; inf if it
    still does at the end) — [OptPZT]'s settling time to 0.1 V."""
    m = (t >= t_from) & (np.abs(x) > threshold)
    if not np.any(m):
        return 0.0
    last = int(np.flatnonzero(m)[-1])
    if last >= len(t) - 1:
        return float('inf')
    return float(t[last + 1] - t_from)


def rms_ratio(controlled: np.ndarray, uncontrolled: np.ndarray) -> float:
    """RMS(controlled) / RMS(uncontrolled) ([DelayKF] §5)."""
    return float(np.sqrt(np.mean(np.square(controlled))) /
                 np.sqrt(np.mean(np.square(uncontrolled))))


def decay_rate(t: np.ndarray, x: np.ndarray, t_from: float = 0.0, floor: float = 3.0,
               window: float = 0.2) -> float:
    """Exponential decay rate σ [1/s] of the oscillation in x after t_from.

    The envelope is max|x − mean| over consecutive windows of `window` s (about half a period
    of the mode or more); σ is the least-squares slope of log(envelope) over the windows up
    to the first one below `floor` (same unit as x: the noise floor is never fitted). 0 if
    fewer than 2 windows qualify."""
    m = t >= t_from
    tt, xx = t[m], x[m] - np.mean(x[m])
    if tt.size < 2:
        return 0.0
    n = max(1, int(round(window / np.median(np.diff(tt)))))
    env, tc = [], []
    for i in range(0, tt.size - n + 1, n):
        e = float(np.max(np.abs(xx[i:i + n])))
        if e <= floor:
            break
        env.append(e)
        tc.append(float(np.mean(tt[i:i + n])))
    if len(env) < 2:
        return 0.0
    return float(-np.polyfit(tc, np.log(env), 1)[0])
