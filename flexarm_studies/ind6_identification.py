"""Dynamic identification of ind6, simulated in-process: [Liang2024]'s Table 4 on our arm.

The joint-elastic plant (models/elastic_joint_plant.py) follows a Fourier excitation
(identification/excitation.py, optimised for cond(W_b)) under a PD + rigid-model
feed-forward loop at 1 kHz; the motor angles θ, speeds θ̇ and motor torques τ are recorded
(as the bag would have them: the plant's joint_states), filtered and differentiated
(identification/signals.py) and identified four ways: OLS or physically consistent, with or
without the eq. 3 friction. A second, different Fourier trajectory validates: torque RMS
per joint of each model against the measured torque.

Two cases:
- clean: no sensor noise, plant friction = the model's eq. 3 (the robot file's);
- noisy + friction mismatch: Gaussian noise on θ, θ̇, τ (NoiseSettings), and a plant friction
  the model cannot represent: 15 % stronger turning forward than backward, and its
  regime 2 beginning at 1.5 ω_l while the model keeps the robot file's ω_l.

Parameter error: the base parameters β̂ against β = K δ_true of the robot file (truth),
relative to |β| (and to the largest |β| of that kind for β near 0); the friction
coefficients are base parameters by themselves.

Which angle: the rigid approximation with motor angles (identification/regressor.py).
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from flexarm_nodes.identification.excitation import ExcitationSettings, design_excitation, limit_box
from flexarm_nodes.identification.pipeline import Identification, Identifier, torque_rms
from flexarm_nodes.identification.robot_model import robot_truth
from flexarm_nodes.identification.signals import FilterSettings, prepare
from flexarm_nodes.models.elastic_joint_friction import PiecewiseFriction
from flexarm_nodes.parameters import param

#: [Liang2024] Table 4, joints 1–5 [N·m]: R1 with the feasibility constraints and the
#: friction model, R2 unconstrained without friction, and the reduction (R2 − R1)/R2 [%]
PAPER_R1 = (14.650, 22.683, 13.826, 6.547, 2.680)
PAPER_R2 = (29.388, 25.806, 16.875, 37.783, 14.737)
PAPER_REDUCTION = (50.150, 12.102, 18.068, 82.672, 81.814)

VARIANTS = (('ols', False), ('ols', True), ('consistent', False), ('consistent', True))


@dataclass(frozen=True)
class NoiseSettings:
    """Sensor noise of the noisy case (Gaussian, per sample at 1 kHz)."""

    position: float = field(default=2e-5, metadata=param('θ noise σ', 'rad', low=0.0,
                                                         high=1.0))
    velocity: float = field(default=5e-3, metadata=param('θ̇ noise σ', 'rad/s', low=0.0,
                                                         high=10.0))
    torque: float = field(default=0.01, metadata=param(
        'τ noise σ as a fraction of each joint torque limit', '', low=0.0, high=1.0))


@dataclass(frozen=True)
class StudySettings:
    """The study's run (module docstring)."""

    robot: str = field(default='ind6', metadata=param('robot file (elastic_joint)'))
    start_pose: str = field(default='p1', metadata=param('named pose the trajectories start '
                                                         'and end at'))
    excitation: ExcitationSettings = ExcitationSettings()
    validation_period: float = field(default=5.0, metadata=param(
        'period of the validation trajectory (random, not optimised)', 's', low=1.0,
        high=60.0))
    validation_seed: int = field(default=7, metadata=param('seed of the validation '
                                                           'trajectory', '', low=0))
    control_hz: float = field(default=1000.0, metadata=param('PD loop and sample rate', 'Hz',
                                                             low=100.0, high=2000.0))
    bandwidth_hz: float = field(default=4.0, metadata=param('PD loop bandwidth', 'Hz',
                                                            low=0.5, high=20.0))
    noise: NoiseSettings = NoiseSettings()
    filters: FilterSettings = FilterSettings()
    seed: int = field(default=0, metadata=param('noise seed', '', low=0))


class MismatchedFriction:
    """The plant friction of the mismatch case: the robot file's eq. 3 with its regime 2
    from `regime2_scale` × ω_l, scaled by (1 + asymmetry) turning forward and
    (1 − asymmetry) turning backward. Quacks like PiecewiseFriction for the plant."""

    def __init__(self, nominal: PiecewiseFriction, asymmetry: float = 0.15,
                 regime2_scale: float = 1.5) -> None:
        self.base = replace(nominal, regime2_speed=nominal.regime2_speed * regime2_scale)
        self.asymmetry = asymmetry
        self.stick_speed = nominal.stick_speed

    def torque(self, w: np.ndarray) -> np.ndarray:
        w = np.asarray(w, dtype=float)
        return self.base.torque(w) * np.where(w >= 0, 1.0 + self.asymmetry,
                                              1.0 - self.asymmetry)

    def max_slope(self) -> np.ndarray:
        return self.base.max_slope() * (1.0 + self.asymmetry)


def simulate(plant, traj, duration: float, settings: StudySettings, rng=None,
             friction=None) -> tuple[np.ndarray, ...]:
    """Run `plant` along the FourierTrajectory `traj` for `duration` [s] from rest at its
    start: τ = τ_ff(θ_d) + K_p (θ_d − θ) + K_d (θ̇_d − θ̇), τ_ff the robot file's rigid model
    with rotors and friction at the desired motion. Returns (t, θ, θ̇, τ) sampled at
    control_hz, with sensor noise when `rng` is given. `friction` replaces the plant's."""
    import pinocchio as pin

    truth = robot_truth(plant)
    model, data = truth.model, truth.model.createData()
    q0 = traj.evaluate(0.0)[0][0]
    plant.reset(q0)
    if friction is not None:
        plant.dyn.friction = friction
    dt = 1.0 / settings.control_hz
    sub = max(1, int(round(dt / plant.internal_step)))
    h = dt / sub
    wc = 2.0 * np.pi * settings.bandwidth_hz
    J = truth.rotor + np.diag(plant.dyn.mass_matrix(q0))
    kp, kd = J * wc * wc, 2.0 * 0.9 * J * wc
    steps = int(round(duration / dt))
    t = np.arange(steps) * dt
    qd_, vd_, ad_ = traj.evaluate(t)
    out_q, out_v, out_tau = (np.zeros((steps, plant.n_joints)) for _ in range(3))
    for k in range(steps):
        th, w = plant.joint_positions(), plant.joint_velocities()
        ff = pin.rnea(model, data, qd_[k], vd_[k], ad_[k]) + truth.rotor * ad_[k] + \
            truth.friction.torque(vd_[k])
        tau = np.clip(ff + kp * (qd_[k] - th) + kd * (vd_[k] - w), -plant.torque_limits,
                      plant.torque_limits)
        out_q[k], out_v[k], out_tau[k] = th, w, tau
        plant.step_n(h, sub, tau)
    if rng is not None:
        ns = settings.noise
        out_q = out_q + rng.normal(0.0, ns.position, out_q.shape)
        out_v = out_v + rng.normal(0.0, ns.velocity, out_v.shape)
        out_tau = out_tau + rng.normal(0.0, 1.0, out_tau.shape) * ns.torque * \
            plant.torque_limits
    return t, out_q, out_v, out_tau


@dataclass(frozen=True)
class VariantResult:
    """One identified model on one case: method, friction flag, the identification, the
    validation torque RMS per joint [N·m] and the base-parameter error (friction models:
    median and max relative error over β, and per joint friction coefficients)."""

    method: str
    friction: bool
    ident: Identification
    rms: np.ndarray
    beta_error_median: float = float('nan')
    beta_error_max: float = float('nan')
    friction_error: np.ndarray | None = None
    predicted: np.ndarray | None = None       # validation torques (M, n) [N·m]


@dataclass(frozen=True)
class CaseResult:
    """One case: its variants, cond(W_b) of its data, the excitation's designed cond(W_b),
    and the validation run's measured torques (M, n) [N·m] on a time grid t (M,) [s]
    (filtered and decimated like the regressor)."""

    name: str
    variants: tuple[VariantResult, ...]
    condition: float
    excitation_condition: float
    validation_t: np.ndarray | None = None
    validation_tau: np.ndarray | None = None


@dataclass(frozen=True)
class StudyResult:
    cases: tuple[CaseResult, ...]
    excitation_condition: tuple[float, float]   # random start, optimised
    joint_names: tuple[str, ...]


def beta_errors(beta_hat: np.ndarray, beta_true: np.ndarray) -> np.ndarray:
    """|β̂ − β| / max(|β|, 1e-2 max|β|) per base parameter."""
    floor = 1e-2 * float(np.max(np.abs(beta_true)))
    return np.abs(beta_hat - beta_true) / np.maximum(np.abs(beta_true), floor)


def run_study(settings: StudySettings = StudySettings(), progress=None) -> StudyResult:
    """The whole study (module docstring); `progress(done, total, note)` after each step."""
    from flexarm_nodes.models.registry import build_plant

    total = 2 + 2 * 2 + 2 * len(VARIANTS)
    done = [0]

    def tick(note: str) -> None:
        done[0] += 1
        if progress is not None:
            progress(done[0], total, note)

    plant = build_plant(settings.robot)
    truth = robot_truth(plant)
    start = np.asarray(plant.spec.poses[settings.start_pose], dtype=float)
    idents = {fr: Identifier(truth.model, truth.thresholds, settings.robot, plant.joint_names,
                             plant.position_limits, friction=fr, filters=settings.filters)
              for fr in (False, True)}
    box = limit_box(start, plant.position_limits, plant.planner_velocity_limits,
                    plant.planner_acceleration_limits, settings.excitation.amplitude)
    exc = design_excitation(idents[True].reg, idents[True].base, start, box,
                            settings.excitation)
    tick('excitation')
    val = design_excitation(idents[True].reg, idents[True].base, start, box,
                            replace(settings.excitation, iterations=0,
                                    period=settings.validation_period,
                                    seed=settings.validation_seed)).trajectory
    tick('validation trajectory')
    rng = np.random.default_rng(settings.seed)
    cases = []
    beta_true = idents[True].base.of(truth.parameters(True))
    n = plant.n_joints
    for name, noisy in (('clean', False), ('noisy + friction mismatch', True)):
        fric = MismatchedFriction(truth.friction) if noisy else None
        data = {}
        for key, traj, dur in (('exc', exc.trajectory, exc.trajectory.period *
                                settings.excitation.periods),
                               ('val', val, 2 * val.period)):
            p = build_plant(settings.robot)
            raw = simulate(p, traj, dur, settings, rng if noisy else None, fric)
            data[key] = prepare(*raw, settings=settings.filters)
            tick(f'{name}: simulate {key}')
        variants = []
        for method, fr in VARIANTS:
            res = idents[fr].identify(data['exc'], method)
            tick(f'{name}: {method}{" + friction" if fr else ""}')
            rms, predicted = np.full(n, np.nan), None
            if res.model is not None:
                predicted, measured = idents[fr].predict(res.model, data['val'])
                rms = torque_rms(predicted, measured)
            extra = {}
            if fr and res.model is not None:
                e = beta_errors(res.model.beta, beta_true)
                fidx = [i for i, nm in enumerate(res.model.base_names)
                        if nm.split('.')[1].startswith('F')]
                fe = np.zeros(n)
                for i in fidx:
                    j = plant.joint_names.index(res.model.base_names[i].split('.')[0])
                    fe[j] = max(fe[j], e[i])
                extra = {'beta_error_median': float(np.median(e)),
                         'beta_error_max': float(np.max(e)), 'friction_error': fe}
            variants.append(VariantResult(method, fr, res, rms, predicted=predicted, **extra))
        v = data['val']
        keep = (v.t >= v.t[0] + settings.filters.edge) & (v.t <= v.t[-1] - settings.filters.edge)
        tv = v.t[np.flatnonzero(keep)[::max(1, int(round(v.fs / settings.filters.rate_hz)))]]
        _, measured = idents[True].filtered(v)
        cases.append(CaseResult(name, tuple(variants), variants[-1].ident.condition,
                                exc.condition, tv - tv[0], measured))
    return StudyResult(tuple(cases), (exc.start_condition, exc.condition),
                       tuple(plant.joint_names))
