"""The link driven by a hub that follows its reference exactly: [OptPZT] §4's simulation,
for a whole population at once.

[OptPZT] §4 integrates the link's equations with the joint angle prescribed by the planned
trajectory (§5 then attributes the experiment's remaining vibration to the joint not
tracking "as assumed"). With θ = q_d(t) the η rows of M z̈ + D ż + K z = B u are

    M_ηη η̈ + D_ηη η̇ + K_ηη η = −M_ηθ q̈_d + B_ηV V,

so y = [η; η̇] obeys ẏ = A_e y + G_a q̈_d + G_V V, discretised exactly with both inputs held
over each sample: y⁺ = Φ_e y + Γ_a a_k + Γ_V V_k, a_k = (q̇_d(t_{k+1}) − q̇_d(t_k))/dt (the
mean acceleration over the sample, so the hub velocity is exact at every sample; a = 0 from
the last reference sample on). The L-type PZT law is the one of :mod:`.batch_sim` (filtered
differentiator, V = clip(−k_V ε̇, ±V_max)); none of the velocity loop's settings act. The
torque recorded is the one the hub must receive to follow: τ = J_θθ q̈_d + m_θηᵀ η̈ (+ the
joint damping c θ̇), at the start of each sample; no torque limit.

Tail: after the move (a = 0) the loop in s = [y; ε̇; ε_prev] is linear, s⁺ = A_cl s, and the
residual energy Σ E_v = sᵀ P s (discrete Lyapunov equation), as in :mod:`.batch_sim`.
Requires a plant whose stiffness and damping do not couple θ to η (K_ηθ = D_ηθ = 0: a rigid
rotation stores no strain), true of piezo_link and fem_link.
"""
from __future__ import annotations

import math

import numpy as np
import scipy.linalg

from flexarm_nodes.models.lti_plant import LtiSingleLinkPlant
from flexarm_nodes.offline.batch_sim import BatchResult, BatchSpecError, LoopSpec, PiezoLinkBatch


class PrescribedHubBatch:
    """Population-wide simulator of the link under a prescribed hub motion (module
    docstring); the interface of :class:`~.batch_sim.PiezoLinkBatch` (`simulate`,
    `tail_energy`). Build once per (plant, LoopSpec). Raises BatchSpecError for a plant that
    is not an LtiSingleLinkPlant, has no PZT while spec.pzt is set, or couples θ to η
    through K or D."""

    def __init__(self, plant: LtiSingleLinkPlant, spec: LoopSpec | None = None) -> None:
        spec = spec if spec is not None else LoopSpec(ideal_hub=True)
        if not isinstance(plant, LtiSingleLinkPlant):
            raise BatchSpecError(f'plant {type(plant).__name__}: expected an '
                                 'LtiSingleLinkPlant (piezo_link, fem_link)')
        if spec.pzt and plant.nu < 2:
            raise BatchSpecError(f'pzt = True: robot {plant.name} has no PZT')
        if np.any(plant.K[1:, 0]) or np.any(plant.D[1:, 0]):
            raise BatchSpecError(f'robot {plant.name}: K or D couples the hub angle to the '
                                 'elastic coordinates; a prescribed hub needs K_ηθ = D_ηθ = 0')
        self.plant, self.spec = plant, spec
        n = plant.n
        m = n - 1
        self.n, self.m = n, m
        Mi = np.linalg.inv(plant.M[1:, 1:])
        A = np.block([[np.zeros((m, m)), np.eye(m)],
                      [-Mi @ plant.K[1:, 1:], -Mi @ plant.D[1:, 1:]]])
        G = np.zeros((2 * m, 2))
        G[m:, 0] = -Mi @ plant.M[1:, 0]
        if plant.nu > 1:
            G[m:, 1] = Mi @ plant.B[1:, 1]
        big = np.zeros((2 * m + 2, 2 * m + 2))
        big[:2 * m, :2 * m] = A
        big[:2 * m, 2 * m:] = G
        E = scipy.linalg.expm(big * spec.dt)
        self.Phi = E[:2 * m, :2 * m]
        self.PhiT = np.ascontiguousarray(self.Phi.T)
        self.g_a = E[:2 * m, 2 * m].copy()
        self.g_v = E[:2 * m, 2 * m + 1].copy()
        self.A_rows = A[m:]                        # η̈ = A_rows y + G[m:] [a; V]
        self.G_rows = G[m:]
        self.c_strain = plant.C_strain[0, 1:].copy()
        self.voltage_limit = min(spec.voltage_limit, plant.voltage_limit) \
            if plant.nu > 1 else 0.0
        self.tau_d = 1.0 / (2 * math.pi * spec.derivative_cutoff_hz)
        self.Q_energy = np.zeros((2 * m, 2 * m))
        self.Q_energy[:m, :m] = 0.5 * plant.K[1:, 1:]
        self.Q_energy[m:, m:] = 0.5 * plant.M[1:, 1:]
        self._P_tail: np.ndarray | None = None

    def simulate(self, q_ref: np.ndarray, v_ref: np.ndarray, q0: float = 0.0,
                 record: bool = True) -> BatchResult:
        """Every row of q_ref/v_ref (P, K) [rad, rad/s], the link at rest at t = 0 (q0 is the
        reference's own start: unused, kept for the PiezoLinkBatch interface). Raises
        BatchSpecError for mismatched or non-finite references."""
        q_ref = np.atleast_2d(np.asarray(q_ref, dtype=float))
        v_ref = np.atleast_2d(np.asarray(v_ref, dtype=float))
        if q_ref.shape != v_ref.shape or q_ref.shape[1] < 1:
            raise BatchSpecError(f'q_ref {q_ref.shape} and v_ref {v_ref.shape}: expected the '
                                 'same shape (population, samples)')
        if not (np.all(np.isfinite(q_ref)) and np.all(np.isfinite(v_ref))):
            raise BatchSpecError('q_ref/v_ref: non-finite values')
        s, m, dt = self.spec, self.m, self.spec.dt
        P, K = q_ref.shape
        acc = np.zeros((P, K))
        acc[:, :-1] = np.diff(v_ref, axis=1) / dt
        Y = np.zeros((P, 2 * m))
        Kh = 0.5 * np.diag(self.plant.K)[1:]
        Mh = 0.5 * np.diag(self.plant.M)[1:]
        modal = np.allclose(self.plant.M[1:, 1:], np.diag(2 * Mh)) and \
            np.allclose(self.plant.K[1:, 1:], np.diag(2 * Kh))
        E = np.empty((P, K))
        out = {k: np.empty((P, K)) for k in ('strain', 'torque', 'voltage', 'vcmd')} \
            if record else None
        vl, gain, tau_d, c = self.voltage_limit, s.pzt_gain, self.tau_d, self.c_strain
        rate, prev = np.zeros(P), np.zeros(P)
        V, Vc, vpeak = np.zeros(P), np.zeros(P), np.zeros(P)
        clipped = np.zeros(P, dtype=bool)
        J, m_th, c_j = self.plant.M[0, 0], self.plant.M[0, 1:], self.plant.D[0, 0]
        for k in range(K):
            eta, deta = Y[:, :m], Y[:, m:]
            if modal:
                E[:, k] = (eta * eta) @ Kh + (deta * deta) @ Mh
            else:
                E[:, k] = np.einsum('pi,ij,pj->p', Y, self.Q_energy, Y)
            eps = eta @ c
            if s.pzt:
                if k:
                    rate = (tau_d * rate + eps - prev) / (tau_d + dt)
                prev = eps
                Vc = -gain * rate
                V = np.minimum(np.maximum(Vc, -vl), vl)
                np.maximum(vpeak, np.abs(Vc), out=vpeak)
                if k == K - 1:
                    clipped = V != Vc
            a = acc[:, k]
            if record:
                ddeta = Y @ self.A_rows.T + a[:, None] * self.G_rows[:, 0] \
                    + V[:, None] * self.G_rows[:, 1]
                out['strain'][:, k] = eps
                out['torque'][:, k] = J * a + ddeta @ m_th + c_j * v_ref[:, k]
                out['voltage'][:, k] = V
                out['vcmd'][:, k] = Vc
            Y = Y @ self.PhiT + a[:, None] * self.g_a
            if s.pzt:
                Y += V[:, None] * self.g_v
        clipped |= v_ref[:, -1] != 0.0
        final = np.column_stack([Y, rate, prev])
        empty = np.empty((P, 0))
        return BatchResult(E, out['strain'] if record else empty,
                           out['torque'] if record else empty,
                           out['voltage'] if record else empty,
                           out['vcmd'] if record else empty,
                           q_ref.copy() if record else empty, final, clipped, vpeak,
                           np.minimum(vpeak, vl))

    def closed_loop_matrix(self) -> np.ndarray:
        """A_cl of s⁺ = A_cl s, s = [y; ε̇; ε_prev] (module docstring), in closed form:
        ε̇⁺ = α ε̇ + β (c y − ε_prev) with α = τ_d/(τ_d + dt), β = 1/(τ_d + dt);
        ε_prev⁺ = c y; y⁺ = Φ_e y − k_V Γ_V ε̇⁺ (with the PZT; else y⁺ = Φ_e y)."""
        m2 = 2 * self.m
        A = np.zeros((m2 + 2, m2 + 2))
        A[:m2, :m2] = self.Phi
        if self.spec.pzt:
            dt, tau_d = self.spec.dt, self.tau_d
            alpha, beta = tau_d / (tau_d + dt), 1.0 / (tau_d + dt)
            row = np.zeros(m2 + 2)                     # ε̇⁺ as a row over s
            row[:self.m] = beta * self.c_strain
            row[m2] = alpha
            row[m2 + 1] = -beta
            A[m2] = row
            A[m2 + 1, :self.m] = self.c_strain
            A[:m2] += -self.spec.pzt_gain * np.outer(self.g_v, row)
        return A

    def tail_matrix(self) -> np.ndarray:
        """P with sᵀ P s = Σ_{j≥0} E_v(s_j) (cached). Raises BatchSpecError if the loop is
        not stable."""
        if self._P_tail is None:
            A = self.closed_loop_matrix()
            ns = A.shape[0]
            k = ns if self.spec.pzt else ns - 2
            A = A[:k, :k]
            rho = float(np.max(np.abs(np.linalg.eigvals(A))))
            if not rho < 1.0:
                raise BatchSpecError(f'closed loop spectral radius {rho:.6f}: expected < 1 '
                                     '(the link does not settle)')
            Q = np.zeros((k, k))
            Q[:2 * self.m, :2 * self.m] = self.Q_energy
            Pm = scipy.linalg.solve_discrete_lyapunov(A.T, Q, method='bilinear')
            self._P_tail = np.zeros((ns, ns))
            self._P_tail[:k, :k] = 0.5 * (Pm + Pm.T)
        return self._P_tail

    def tail_energy(self, final: np.ndarray) -> np.ndarray:
        """Σ_{k≥K} E_v(t_k) · dt [J·s] from the states at t_K (BatchResult.final)."""
        P = self.tail_matrix()
        return np.einsum('pi,ij,pj->p', final, P, final) * self.spec.dt


def batch_for(plant: LtiSingleLinkPlant, spec: LoopSpec | None = None
              ) -> PiezoLinkBatch | PrescribedHubBatch:
    """The population simulator `spec` (default LoopSpec()) asks for: PrescribedHubBatch if
    spec.ideal_hub, else the closed velocity loop of PiezoLinkBatch."""
    spec = spec if spec is not None else LoopSpec()
    return PrescribedHubBatch(plant, spec) if spec.ideal_hub else PiezoLinkBatch(plant, spec)
