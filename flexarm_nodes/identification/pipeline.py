"""One identification from prepared samples: regressor, base parameters, OLS or the
physically consistent fit, the model file's content and the physical check (ROS-free)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.identification.consistent import (
    ConsistentSettings,
    consistent_least_squares,
    feasibility,
)
from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.identified_model import METHODS, IdentifiedModel
from flexarm_nodes.identification.ols import ordinary_least_squares
from flexarm_nodes.identification.physical import Violation, violations
from flexarm_nodes.identification.regressor import (
    BaseParameters,
    FrictionThresholds,
    RigidRegressor,
    base_parameters,
)
from flexarm_nodes.identification.signals import FilterSettings, JointSamples, parallel_filter


@dataclass(frozen=True)
class Identification:
    """The outcome: status ('ok' or why not), the model (None unless ok), the condition
    number of W_b, the physically impossible parameters (for OLS: those of the least
    violating completion of β̂, consistent.feasibility; for the consistent fit: none
    beyond the solver's tolerance) and the worst violation t* (≤ 0: physical)."""

    status: str
    model: IdentifiedModel | None
    condition: float
    impossible: tuple[Violation, ...]
    worst: float


class Identifier:
    """Regressor and base parameters of one robot, built once; `identify` per data set."""

    def __init__(self, model, thresholds: FrictionThresholds, robot: str,
                 joint_names, position_limits, friction: bool = True,
                 filters: FilterSettings | None = None) -> None:
        self.reg = RigidRegressor(model, thresholds, friction=friction)
        self.filters = filters if filters is not None else FilterSettings()
        self.base: BaseParameters = base_parameters(self.reg, position_limits)
        self.robot, self.joint_names = robot, tuple(joint_names)
        self.thresholds, self.friction = thresholds, friction

    def identify(self, data: JointSamples, method: str,
                 settings: ConsistentSettings | None = None,
                 tol: float = 1e-6) -> Identification:
        """Identify from `data` by `method` (ols | consistent); BLAS single-threaded
        (excitation.design_excitation says why)."""
        from threadpoolctl import threadpool_limits

        with threadpool_limits(limits=1, user_api='blas'):
            return self._identify(data, method, settings if settings is not None
                                  else ConsistentSettings(), tol)

    def _identify(self, data, method, settings, tol) -> Identification:
        if method not in METHODS:
            raise IdentificationError(f'method = {method!r}: expected one of '
                                      + ', '.join(METHODS))
        Wb, tau = self.filtered(data)
        tau = tau.ravel()
        fit = ordinary_least_squares(Wb, tau)
        n = self.reg.n
        if method == 'ols':
            check = feasibility(fit.beta, self.base, n, settings.solver)
            bad = tuple(violations(check.delta, self.reg.names, n, tol)) \
                if check.delta is not None and check.worst > tol else ()
            model = self._model('ols', fit.beta, None, tau.size, fit.residual_rms)
            return Identification('ok', model, fit.condition, bad, check.worst)
        res = consistent_least_squares(Wb, tau, self.base, n, settings)
        if not res.ok:
            return Identification(f'solver: {res.status}', None, fit.condition, (),
                                  float('nan'))
        bad = tuple(violations(res.delta, self.reg.names, n, tol))
        worst = -min(min(float(np.linalg.eigvalsh(_pseudo(res.delta, k))[0])
                         for k in range(n)), float(np.min(res.delta[10 * n:])))
        model = self._model('consistent', res.beta, res.delta, tau.size, res.residual_rms)
        return Identification('ok', model, fit.condition, bad, worst)

    def filtered(self, data: JointSamples) -> tuple[np.ndarray, np.ndarray]:
        """(W_b, τ (M, n)) of `data`, parallel-filtered (signals.parallel_filter)."""
        W = self.reg.stack(data.q, data.qd, data.qdd)
        Wf, tf = parallel_filter(W, data, self.filters)
        return self.base.regressor(Wf), tf

    def validation_rms(self, ident: IdentifiedModel, data: JointSamples) -> np.ndarray:
        """Torque RMS per joint [N·m] of `ident` on other data, filtered alike."""
        predicted, measured = self.predict(ident, data)
        return torque_rms(predicted, measured)

    def predict(self, ident: IdentifiedModel, data: JointSamples
                ) -> tuple[np.ndarray, np.ndarray]:
        """(predicted, measured) torques (M, n) [N·m] on `data`, both filtered alike."""
        Wb, tf = self.filtered(data)
        return (Wb @ ident.beta).reshape(tf.shape), tf

    def _model(self, method, beta, delta, samples, rms) -> IdentifiedModel:
        return IdentifiedModel(self.robot, method, self.friction, self.joint_names,
                               self.thresholds, self.base.names, np.asarray(beta), delta,
                               samples, rms)


def _pseudo(delta: np.ndarray, k: int) -> np.ndarray:
    from flexarm_nodes.identification.physical import pseudo_inertia

    return pseudo_inertia(delta[10 * k:10 * k + 10])


def torque_rms(tau_model: np.ndarray, tau_measured: np.ndarray) -> np.ndarray:
    """RMS of the torque error per joint [N·m], (n,)."""
    e = np.asarray(tau_model, dtype=float) - np.asarray(tau_measured, dtype=float)
    return np.sqrt(np.mean(e * e, axis=0))
