"""The estimator core: measurements + applied inputs → modal state and disturbance estimate.

Builds the modal model (:mod:`.modal`) of a LinearModel, discretises it at the sensor period,
and runs the augmented Kalman filter (:mod:`.kalman`) on it. Measurements are the selected
strain gauges [µε] then the accelerometer axes [m/s²], taken as deviations from a baseline
(the first sample when the arm starts at rest, `baseline='first_sample'`, which removes static
strain offsets and gravity in the accelerometer; or the raw values, 'zero').

Known inputs per step (those of the last interval): joint torques (free joints, when
`torque_input='known'`) or joint accelerations (clamped joints), and PZT voltages. With
`torque_input='unknown'` the joint torque itself is the disturbance to estimate ([DelayKF]:
an external hub torque). For a configuration-dependent robot (tudora3), `relinearize` swaps in
the model at a new configuration, keeping the state (modes sign-aligned by mass-weighted
overlap with the previous shapes).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from flexarm_nodes.estimation.errors import EstimatorConfigError
from flexarm_nodes.estimation.kalman import DisturbanceKalman, Estimate, KalmanSettings
from flexarm_nodes.estimation.modal import (
    JOINT_TREATMENTS,
    DiscreteModel,
    discretize,
    modal_model,
)
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.parameters import param

TORQUE_INPUTS = ('known', 'unknown')
BASELINES = ('first_sample', 'zero')


@dataclass(frozen=True)
class EstimatorSettings:
    """Estimator configuration; each field's metadata gives its unit and range. The 'model'
    group (sample period, joints, modes, measurements, inputs) fixes the discrete modal model
    that lqr_hybrid designs on too; the 'filter' group tunes the Kalman filter."""

    dt: float = field(default=0.002, metadata=param(
        "sample period of the model (the plant's sensor period)", 's', low=1e-5, high=1.0,
        read_only=True, name='sensor_period', group='model'))
    joints: str = field(default='free', metadata=param(
        "joint treatment: 'free' (torque-driven hub, [DelayKF]) or 'clamped' "
        "(velocity-controlled joints, accelerations as input)", choices=JOINT_TREATMENTS,
        read_only=True, group='model'))
    n_modes: int = field(default=0, metadata=param(
        'flexible modes kept (0 = all of the robot model)', '', low=0, high=100,
        read_only=True, group='model'))
    use_strain: bool = field(default=True, metadata=param(
        'measure the strain gauges', read_only=True, group='model'))
    use_accel: bool = field(default=True, metadata=param(
        'measure the tip accelerometer', read_only=True, group='model'))
    torque_input: str = field(default='known', metadata=param(
        "joint torque from joint_states.effort is a known input ('known') or the disturbance "
        "to estimate ('unknown')", choices=TORQUE_INPUTS, read_only=True, group='model'))
    input_delay_steps: int = field(default=0, metadata=param(
        'h: samples between a pzt_voltage message and its action in the plant', 'samples',
        low=0, high=100, read_only=True, group='model'))
    process_std: float = field(default=1e-6, metadata=param(
        'process noise std per step on each modal state', '', low=1e-15, high=1e3,
        read_only=True, group='filter'))
    disturbance_rate_std: float = field(default=0.05, metadata=param(
        'random-walk intensity of the disturbance torque', 'N·m/√s', low=1e-12, high=1e6,
        read_only=True, group='filter'))
    strain_noise_std: float = field(default=0.1, metadata=param(
        'strain measurement noise std', 'µε', low=1e-9, high=1e6, read_only=True,
        group='filter'))
    accel_noise_std: float = field(default=0.05, metadata=param(
        'accelerometer noise std', 'm/s²', low=1e-9, high=1e6, read_only=True,
        group='filter'))
    baseline: str = field(default='first_sample', metadata=param(
        'measurement baseline removed before filtering', choices=BASELINES, read_only=True,
        group='filter'))
    nis_window: int = field(default=500, metadata=param(
        'samples in the NIS consistency window', 'samples', low=10, high=100000,
        read_only=True, group='filter'))

    def validate(self) -> None:
        if self.torque_input not in TORQUE_INPUTS:
            raise EstimatorConfigError(f'torque_input = {self.torque_input!r}: expected one '
                                       'of ' + ', '.join(TORQUE_INPUTS))
        if self.baseline not in BASELINES:
            raise EstimatorConfigError(f'baseline = {self.baseline!r}: expected one of '
                                       + ', '.join(BASELINES))
        for name in ('process_std', 'disturbance_rate_std', 'strain_noise_std',
                     'accel_noise_std'):
            v = getattr(self, name)
            if not (np.isfinite(v) and v > 0):
                raise EstimatorConfigError(f'{name} = {v!r}: must be > 0')
        if self.input_delay_steps < 0:
            raise EstimatorConfigError(f'input_delay_steps = {self.input_delay_steps}: must '
                                       'be >= 0')


def build_discrete_model(lm: LinearModel, s: EstimatorSettings) -> DiscreteModel:
    """The discrete modal model both the estimator and lqr_hybrid use (same settings →
    same matrices)."""
    mm = modal_model(lm, joints=s.joints, n_modes=s.n_modes or None,
                     use_strain=s.use_strain, use_accel=s.use_accel)
    return discretize(mm, s.dt)


class ModalEstimator:
    """The estimator of the module docstring."""

    def __init__(self, lm: LinearModel, settings: EstimatorSettings) -> None:
        settings.validate()
        self.settings = settings
        self.n_joints = lm.n_joints
        self.n_pzt = lm.B.shape[1] - lm.n_joints
        self._lm = lm
        self._build(lm)
        self._baseline: np.ndarray | None = None
        self.last: Estimate | None = None

    def _build(self, lm: LinearModel) -> None:
        s = self.settings
        self.dm = build_discrete_model(lm, s)
        mm = self.dm.model
        self.strain_rows = [i for i, n in enumerate(mm.output_names)
                            if not n.startswith('accel_')]
        self.accel_axes = ['xyz'.index(n[-1]) for n in mm.output_names
                           if n.startswith('accel_')]
        std = [s.strain_noise_std] * len(self.strain_rows) + \
              [s.accel_noise_std] * len(self.accel_axes)
        ks = KalmanSettings(process_std=s.process_std,
                            disturbance_rate_std=s.disturbance_rate_std,
                            measurement_std=tuple(std))
        delayed = list(range(self.n_joints, self.n_joints + self.n_pzt))
        self.kf = DisturbanceKalman(self.dm, ks, delayed_inputs=delayed,
                                    h=s.input_delay_steps, nis_window=s.nis_window)

    @property
    def mode_names(self) -> tuple[str, ...]:
        return self.dm.model.mode_names

    @property
    def dist_names(self) -> tuple[str, ...]:
        return self.dm.model.dist_names if self.kf.nf else ()

    @property
    def n_modes(self) -> int:
        return self.dm.model.n_modes

    def reset(self) -> None:
        self.kf.reset()
        self._baseline = None
        self.last = None

    def measurement(self, strain: np.ndarray | None, accel: np.ndarray | None) -> np.ndarray:
        """The filter's measurement vector (selected channels) from full sensor vectors."""
        parts = []
        if self.strain_rows:
            if strain is None:
                raise EstimatorConfigError('this estimator needs strain measurements')
            parts.append(np.asarray(strain, dtype=float)[self._gauge_index()])
        if self.accel_axes:
            if accel is None:
                raise EstimatorConfigError('this estimator needs tip acceleration')
            parts.append(np.asarray(accel, dtype=float)[self.accel_axes])
        return np.concatenate(parts)

    def _gauge_index(self) -> list[int]:
        names = self._lm.gauge_names
        out = self.dm.model.output_names
        return [names.index(out[i]) if out[i] in names else i for i in self.strain_rows]

    def step(self, strain, accel, *, joint_torque=None, joint_accel=None,
             pzt=None) -> Estimate:
        """Estimate at step k from y_k and the inputs held over the last interval."""
        y = self.measurement(strain, accel)
        if self._baseline is None:
            self._baseline = y.copy() if self.settings.baseline == 'first_sample' \
                else np.zeros_like(y)
        nj = self.n_joints
        u = np.zeros(nj + self.n_pzt)
        if self.settings.joints == 'clamped':
            if joint_accel is not None:
                u[:nj] = joint_accel
        elif self.settings.torque_input == 'known' and joint_torque is not None:
            u[:nj] = joint_torque
        if pzt is not None and self.n_pzt:
            u[nj:] = pzt
        est = self.kf.step(y - self._baseline, u)
        self.last = est
        return est

    def relinearize(self, lm: LinearModel) -> None:
        """Swap in the model at a new configuration, keeping state and covariance."""
        old_shapes, M = self.dm.model.shapes, lm.M
        x, P, hist = self.kf.state.reshape(-1, 1).copy(), self.kf.kf.P.copy(), self.kf.history
        nis, steps, u_prev = self.kf.nis, self.kf.steps, self.kf._u_prev
        self._lm = lm
        self._build(lm)
        new = self.dm.model.shapes
        if new.shape == old_shapes.shape and self.kf.kf.x.shape == x.shape:
            sign = np.sign(np.einsum('ij,ik,kj->j', new, M, old_shapes))
            sign[sign == 0] = 1.0
            flip = np.concatenate([sign, sign, np.ones(self.kf.nf)])
            self.kf.kf.x = x * flip.reshape(-1, 1)
            self.kf._x = self.kf.kf.x.reshape(-1).copy()
            self.kf.kf.P = P * np.outer(flip, flip)
            self.kf.history = hist
            self.kf.nis, self.kf.steps, self.kf._u_prev = nis, steps, u_prev
