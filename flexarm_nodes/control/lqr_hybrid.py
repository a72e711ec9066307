"""Hybrid LQR + disturbance feed-forward on the delay-free model ([DelayKF] §4, eq. 32–38):

    u_k = −K ẑ_k − K_f f̂_k,   ẑ_k = x̂_k + S_k

x̂ and f̂ come from the estimator (:mod:`flexarm_nodes.estimation.kalman`); S_k from the law's
own history of computed inputs (the same delay-free transform the estimator uses), K from the
discrete LQR on (Φ, Γ̄ = Φ^{−h} Γ) with Q = Q0·I and R = r·I, K_f = Γ̄⁺ Γ_f; with
cost='predicted' Q acts on x̂_{k+h} = Φ^h ẑ instead (`lqr.delay_design`). The inputs are the
PZT voltages (the robot's delayed inputs), saturated at the voltage limit; the computed u_k
acts h samples later (the plant's input delay, or this law's own FIFO with `apply_delay`).
"""
from __future__ import annotations

import numpy as np

from flexarm_nodes.control.damping import DampingInput, DampingLaw, DampingOutput
from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.lqr import delay_design
from flexarm_nodes.estimation.delay_free import DelayFreeTransform, InputHistory
from flexarm_nodes.estimation.modal import DiscreteModel


class LqrHybrid(DampingLaw):
    """The law of the module docstring for one DiscreteModel (inputs [τ; V] or [a; V])."""

    name = 'lqr_hybrid'
    trigger = 'estimate'
    uses_pzt = True

    def __init__(self, dm: DiscreteModel, n_joints: int, *, q0: float = 1e8, r: float = 1.0,
                 h: int = 0, feedforward: bool = True, voltage_limit: float = 150.0,
                 apply_delay: bool = False, cost: str = 'delay_free') -> None:
        n_in = dm.Gamma_u.shape[1]
        n_pzt = n_in - n_joints
        if n_pzt < 1:
            raise ControlConfigError('lqr_hybrid drives PZT actuators; this robot has none')
        super().__init__(n_joints, n_pzt)
        if not (q0 > 0 and r > 0):
            raise ControlConfigError(f'lqr_q0 = {q0!r} and lqr_r = {r!r} must be > 0')
        if not voltage_limit > 0:
            raise ControlConfigError(f'voltage_limit = {voltage_limit!r}: must be > 0 V')
        self.dm = dm
        self.idx_d = list(range(n_joints, n_in))
        self.delay = DelayFreeTransform(dm.Phi, dm.Gamma_u[:, self.idx_d], h)
        self.history = InputHistory(h, n_pzt)
        self.fifo = InputHistory(h if apply_delay else 0, n_pzt)
        self.feedforward = bool(feedforward)
        self.voltage_limit = float(voltage_limit)
        self.q0, self.r = float(q0), float(r)
        self.cost = cost
        self.design()

    def design(self) -> None:
        nx = self.dm.Phi.shape[0]
        self.K, self.P, self.K_f = delay_design(
            self.dm.Phi, self.delay.Gamma_bar, self.dm.Gamma_f, self.delay.h,
            self.q0 * np.eye(nx), self.r * np.eye(self.n_pzt), self.cost)

    def set_weights(self, q0: float | None = None, r: float | None = None) -> None:
        """Redesign with new weights (keeps the old gains if the design fails)."""
        old = (self.q0, self.r, self.K, self.P, self.K_f)
        self.q0 = self.q0 if q0 is None else float(q0)
        self.r = self.r if r is None else float(r)
        try:
            self.design()
        except Exception:
            self.q0, self.r, self.K, self.P, self.K_f = old
            raise

    def reset(self) -> None:
        self.history.reset()
        self.fifo.reset()

    def control(self, x_hat: np.ndarray, f_hat: np.ndarray | None) -> np.ndarray:
        """u_k (saturated) for the estimate at k; records it in the history."""
        z = self.delay.to_delay_free(x_hat, self.history.pending())
        u = -self.K @ z
        if self.feedforward and f_hat is not None and f_hat.size:
            u = u - self.K_f[:, :f_hat.size] @ f_hat
        u = np.clip(u, -self.voltage_limit, self.voltage_limit)
        self.history.push(u)
        return u

    def step(self, t: float, dt: float, inp: DampingInput) -> DampingOutput:
        if inp.modal_state is None:
            return self.zero()
        u = self.control(np.asarray(inp.modal_state, dtype=float),
                         None if inp.disturbance is None else np.asarray(inp.disturbance))
        return DampingOutput(np.zeros(self.n_joints), self.fifo.push(u))
