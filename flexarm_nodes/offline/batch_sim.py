"""Vectorised closed-loop simulation of a whole population of `piezo_link` moves at once.

The plant is the exactly discretised (zero-order hold) LTI model of
:class:`~flexarm_nodes.models.lti_plant.LtiSingleLinkPlant`, x = [θ; η; θ̇; η̇],
x⁺ = Φ x + Γ_τ τ + Γ_V V, propagated for P individuals in one array operation
(X[P, nx] @ Φᵀ + τ[P] Γ_τ + V[P] Γ_V). Per sample k (t_k = k dt, the order of
:func:`flexarm_nodes.control.closed_loop.run_closed_loop`, noise-free sensors):

1. strain ε_k = c_ε z_k [µε] (the root gauge);
2. L-type PZT feedback (optional, :class:`~flexarm_nodes.control.pzt_velocity.PztVelocityFeedback`):
   ε̇_k = (τ_d ε̇_{k−1} + ε_k − ε_{k−1}) / (τ_d + dt) (ε̇_0 = 0), V_k = clip(−k_V ε̇_k, ±V_max);
3. reference μ_k = q̇_d(t_k) + k_pos (q_d(t_k) − θ_k) (the trajectory executor);
4. shaper (:class:`~flexarm_nodes.control.limits.VelocityShaper`, no position limits):
   μ̄ ← clip(μ̄ + clip(clip(μ_k, ±v_max) − μ̄, ±a_max dt), ±v_max), v_cmd = μ̄;
5. PI velocity loop with back-calculation anti-windup
   (:class:`~flexarm_nodes.control.pi.PIVelocityLoop`), gains from the bandwidth and the
   joint inertia (k_p = 2ζωJ, k_i = ω²J, k_aw = k_i/k_p): e = v_cmd − θ̇,
   τ_u = k_p e + I + dt k_i e, τ = clip(τ_u, ±τ_max), I ← I + dt (k_i e + k_aw (τ − τ_u));
6. τ_k, V_k held over [t_k, t_k+1).

Vibration energy (elastic part of the link's energy, hub motion excluded):
E_v = ½ η̇ᵀ M_ηη η̇ + ½ ηᵀ K_ηη η [J].

Tail: once the move has ended and no limit acts any more, the whole loop (plant, PI,
shaper, differentiator) is linear in s = [x − (q_f, 0…); I; μ̄; ε̇; ε_prev]:
s⁺ = A_cl s. The energy summed over every later sample is then sᵀ P s with
P = A_clᵀ P A_cl + Q_E (discrete Lyapunov equation), so the residual energy until the
vibration has died out needs no long simulation. A_cl is obtained from the same step
function applied to unit states (exact: the step is linear while nothing clips).

Not modelled here (they are in the plant class): the hub's end stops and the motor's
torque–speed line (a run that touches neither is identical), wrenches, sensor noise.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from flexarm_nodes.control.pi import gains_from_bandwidth
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.lti_plant import LtiSingleLinkPlant
from flexarm_nodes.parameters import param


class BatchSpecError(ConfigError):
    """A batch-simulation setting or input is invalid; the message names it and the range."""


@dataclass(frozen=True)
class LoopSpec:
    """The inner loop simulated around each move: the velocity_controller's law with the
    values `flexarm cascade` and the piezo_link cascade test give it (PI at 10 Hz; the
    node's own default is 8 Hz), and the pzt_velocity law's."""

    dt: float = field(default=0.002, metadata=param(
        'sample period of the loop (the 500 Hz sensor rate)', 's', low=1e-4, high=0.05))
    bandwidth_hz: float = field(default=10.0, metadata=param(
        'PI velocity-loop bandwidth (k_p = 2ζωJ, k_i = ω²J)', 'Hz', low=0.01, high=200.0))
    pi_damping: float = field(default=1.0, metadata=param(
        'damping ratio ζ of the PI + inertia poles', '', low=0.1, high=5.0))
    k_pos: float = field(default=5.0, metadata=param(
        'trajectory position-correction gain', '1/s', low=0.0, high=1000.0))
    velocity_max: float = field(default=10.0, metadata=param(
        'shaper velocity limit', 'rad/s', low=0.01, high=1000.0))
    acceleration_max: float = field(default=80.0, metadata=param(
        'shaper rate limit of the velocity reference', 'rad/s²', low=0.01, high=1e5))
    pzt: bool = field(default=False, metadata=param(
        'L-type PZT velocity feedback in the loop'))
    pzt_gain: float = field(default=-0.02, metadata=param(
        'PZT feedback gain k_V in V = −k_V ε̇', 'V·s/µε', low=-10.0, high=10.0))
    derivative_cutoff_hz: float = field(default=200.0, metadata=param(
        'cutoff of the strain differentiator', 'Hz', low=0.1, high=1e4))
    voltage_limit: float = field(default=150.0, metadata=param(
        'PZT voltage limit |V| ≤ V_max', 'V', low=1e-3, high=1e4))
    ideal_hub: bool = field(default=False, metadata=param(
        'the hub follows q_d exactly (no velocity loop: [OptPZT] §4\'s simulation; '
        'simulated by offline.prescribed_hub)'))

    def __post_init__(self) -> None:
        for name in ('dt', 'bandwidth_hz', 'pi_damping', 'velocity_max', 'acceleration_max',
                     'derivative_cutoff_hz', 'voltage_limit'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise BatchSpecError(f'{name} = {v!r}: expected a finite value > 0')
        for name in ('k_pos', 'pzt_gain'):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise BatchSpecError(f'{name} = {v!r}: expected a finite value')
        if self.k_pos < 0:
            raise BatchSpecError(f'k_pos = {self.k_pos!r}: expected a value >= 0 [1/s]')


@dataclass(frozen=True)
class BatchResult:
    """One batch run of P individuals over K samples (t_k = k dt, k = 0..K−1).

    energy: (P, K) vibration energy E_v at t_k [J]; strain, torque, voltage: (P, K) at t_k
    (torque and voltage as applied over [t_k, t_k+1)); voltage_command: (P, K) before the
    ±V_max saturation; theta: (P, K) hub angle (the recorded arrays are empty when not
    recording); final: (P, ns) loop state s at t_K (module docstring), the input of
    :meth:`PiezoLinkBatch.tail_energy`; clipped_last: (P,) whether any limit acted on the
    last sample (the tail is then an approximation); peak_voltage_command, peak_voltage:
    (P,) max |V| over the run before and after the saturation [V] (also when not
    recording)."""

    energy: np.ndarray
    strain: np.ndarray
    torque: np.ndarray
    voltage: np.ndarray
    voltage_command: np.ndarray
    theta: np.ndarray
    final: np.ndarray
    clipped_last: np.ndarray
    peak_voltage_command: np.ndarray
    peak_voltage: np.ndarray


class PiezoLinkBatch:
    """Population-wide closed-loop simulator of one LTI single-link plant (module docstring).

    Build once per (plant, LoopSpec); `simulate` and `tail_energy` may then be called any
    number of times. Raises BatchSpecError if the plant has no PZT while spec.pzt is set.
    gain_inertia [kg·m²]: the joint inertia the PI gains are tuned for (default: the plant's
    own; a model-error study passes the nominal model's, offline/plant_mismatch.py)."""

    def __init__(self, plant: LtiSingleLinkPlant, spec: LoopSpec = LoopSpec(), *,
                 gain_inertia: float | None = None) -> None:
        if not isinstance(plant, LtiSingleLinkPlant):
            raise BatchSpecError(f'plant {type(plant).__name__}: expected an '
                                 'LtiSingleLinkPlant (piezo_link, fem_link)')
        if spec.pzt and plant.nu < 2:
            raise BatchSpecError(f'pzt = True: robot {plant.name} has no PZT')
        if spec.ideal_hub:
            raise BatchSpecError('ideal_hub = True: the velocity loop is not simulated; use '
                                 'offline.prescribed_hub.batch_for (PrescribedHubBatch)')
        self.plant, self.spec = plant, spec
        n = plant.n
        self.n, self.nx = n, 2 * n
        Phi, Gam = plant.discrete(spec.dt)
        self.PhiT = np.ascontiguousarray(Phi.T)
        self.g_tau = Gam[:, 0].copy()
        self.g_v = Gam[:, 1].copy() if plant.nu > 1 else np.zeros(self.nx)
        self.c_strain = plant.C_strain[0].copy()
        J = float(np.diag(plant.M)[0]) if gain_inertia is None else float(gain_inertia)
        if not (math.isfinite(J) and J > 0):
            raise BatchSpecError(f'gain_inertia = {gain_inertia!r}: expected a finite value > 0')
        kp, ki = gains_from_bandwidth(np.array([J]), spec.bandwidth_hz, spec.pi_damping)
        self.kp, self.ki = float(kp[0]), float(ki[0])
        self.k_aw = self.ki / self.kp
        self.torque_limit = plant.torque_limit
        self.voltage_limit = min(spec.voltage_limit, plant.voltage_limit) \
            if plant.nu > 1 else 0.0
        self.tau_d = 1.0 / (2 * math.pi * spec.derivative_cutoff_hz)
        Kee = plant.K[1:, 1:]
        Mee = plant.M[1:, 1:]
        self.Q_energy = np.zeros((self.nx, self.nx))
        self.Q_energy[1:n, 1:n] = 0.5 * Kee
        self.Q_energy[n + 1:, n + 1:] = 0.5 * Mee
        self._P_tail: np.ndarray | None = None

    # ------------------------------------------------------------------ simulation
    def simulate(self, q_ref: np.ndarray, v_ref: np.ndarray, q0: float = 0.0,
                 record: bool = True) -> BatchResult:
        """Run every row of q_ref/v_ref (P, K) [rad, rad/s] from rest at θ = q0 (the
        reference is held at its last column afterwards; see tail_energy).
        Raises BatchSpecError for mismatched or non-finite references."""
        q_ref = np.atleast_2d(np.asarray(q_ref, dtype=float))
        v_ref = np.atleast_2d(np.asarray(v_ref, dtype=float))
        if q_ref.shape != v_ref.shape or q_ref.shape[1] < 1:
            raise BatchSpecError(f'q_ref {q_ref.shape} and v_ref {v_ref.shape}: expected the '
                                 'same shape (population, samples)')
        if not (np.all(np.isfinite(q_ref)) and np.all(np.isfinite(v_ref))):
            raise BatchSpecError('q_ref/v_ref: non-finite values')
        s = self.spec
        P, K = q_ref.shape
        n, dt = self.n, s.dt
        X = np.zeros((P, self.nx))
        X[:, 0] = q0
        integ = np.zeros(P)
        mu = np.zeros(P)
        rate = np.zeros(P)
        prev = np.zeros(P)
        E = np.empty((P, K))
        out = {k: np.empty((P, K)) for k in ('strain', 'torque', 'voltage', 'vcmd', 'theta')} \
            if record else None
        kp, ki, kaw, tl = self.kp, self.ki, self.k_aw, self.torque_limit
        vmax, step = s.velocity_max, s.acceleration_max * dt
        vl, gain, tau_d = self.voltage_limit, s.pzt_gain, self.tau_d
        c = self.c_strain
        Kh = 0.5 * np.diag(self.plant.K)[1:]         # a modal plant (piezo_link): diagonal
        Mh = 0.5 * np.diag(self.plant.M)[1:]
        modal = np.allclose(self.plant.K[1:, 1:], np.diag(np.diag(self.plant.K)[1:])) and \
            np.allclose(self.plant.M[1:, 1:], np.diag(np.diag(self.plant.M)[1:]))
        V = np.zeros(P)
        Vc = np.zeros(P)
        clipped = np.zeros(P, dtype=bool)
        vpeak = np.zeros(P)
        for k in range(K):
            z = X[:, :n]
            eta, deta = X[:, 1:n], X[:, n + 1:]
            if modal:
                E[:, k] = (eta * eta) @ Kh + (deta * deta) @ Mh
            else:
                E[:, k] = np.einsum('pi,ij,pj->p', X, self.Q_energy, X)
            if s.pzt or record:
                eps = z @ c
            if s.pzt:
                if k:
                    rate = (tau_d * rate + eps - prev) / (tau_d + dt)
                prev = eps
                Vc = -gain * rate
                V = np.minimum(np.maximum(Vc, -vl), vl)
                np.maximum(vpeak, np.abs(Vc), out=vpeak)
            m = v_ref[:, k] + s.k_pos * (q_ref[:, k] - X[:, 0])
            target = np.minimum(np.maximum(m, -vmax), vmax)
            if k == K - 1:
                clipped = (np.abs(m) > vmax) | (np.abs(target - mu) > step)
            mu = mu + np.minimum(np.maximum(target - mu, -step), step)
            mu = np.minimum(np.maximum(mu, -vmax), vmax)
            e = mu - X[:, n]
            ki_e = ki * e
            tau_u = kp * e + integ + dt * ki_e
            tau = np.minimum(np.maximum(tau_u, -tl), tl)
            integ = integ + dt * (ki_e + kaw * (tau - tau_u))
            if record:
                out['strain'][:, k] = eps
                out['torque'][:, k] = tau
                out['voltage'][:, k] = V
                out['vcmd'][:, k] = Vc
                out['theta'][:, k] = X[:, 0]
            if k == K - 1:
                clipped |= tau != tau_u
                if s.pzt:
                    clipped |= V != Vc
            X = X @ self.PhiT + tau[:, None] * self.g_tau
            if s.pzt:
                X += V[:, None] * self.g_v
        qf = q_ref[:, -1]
        Xs = X.copy()
        Xs[:, 0] -= qf
        final = np.column_stack([Xs, integ, mu, rate, prev])
        empty = np.empty((P, 0))
        return BatchResult(E, out['strain'] if record else empty,
                           out['torque'] if record else empty,
                           out['voltage'] if record else empty,
                           out['vcmd'] if record else empty,
                           out['theta'] if record else empty, final, clipped, vpeak,
                           np.minimum(vpeak, vl))

    # ------------------------------------------------------------------ linear tail
    def closed_loop_matrix(self) -> np.ndarray:
        """A_cl of the linear tail s⁺ = A_cl s (module docstring), from the step function
        applied to unit states with a zero reference (no limit acts at unit amplitude × h)."""
        ns = self.nx + 4
        h = 1e-6
        S = np.vstack([np.zeros(ns), h * np.eye(ns)])
        nxt = self._step_states(S)
        return ((nxt[1:] - nxt[0]) / h).T

    def _step_states(self, S: np.ndarray) -> np.ndarray:
        """One loop step from loop states S (P, ns) with q_ref = v_ref = 0 (no first-sample
        special case: the differentiator is running)."""
        s, n, dt = self.spec, self.n, self.spec.dt
        X = S[:, :self.nx]
        integ, mu, rate, prev = (S[:, self.nx + i] for i in range(4))
        V = np.zeros(len(S))
        if s.pzt:
            eps = X[:, :n] @ self.c_strain
            rate = (self.tau_d * rate + eps - prev) / (self.tau_d + dt)
            prev = eps
            V = np.clip(-s.pzt_gain * rate, -self.voltage_limit, self.voltage_limit)
        m = s.k_pos * (0.0 - X[:, 0])
        target = np.clip(m, -s.velocity_max, s.velocity_max)
        step = s.acceleration_max * dt
        mu = np.clip(mu + np.clip(target - mu, -step, step), -s.velocity_max, s.velocity_max)
        e = mu - X[:, n]
        tau_u = self.kp * e + integ + dt * self.ki * e
        tau = np.clip(tau_u, -self.torque_limit, self.torque_limit)
        integ = integ + dt * (self.ki * e + self.k_aw * (tau - tau_u))
        Xn = X @ self.PhiT + tau[:, None] * self.g_tau + V[:, None] * self.g_v
        return np.column_stack([Xn, integ, mu, rate, prev])

    def tail_matrix(self) -> np.ndarray:
        """P with sᵀ P s = Σ_{j≥0} E_v(s_j) (discrete Lyapunov equation; cached). Raises
        BatchSpecError if the closed loop is not stable (no finite residual energy)."""
        if self._P_tail is None:
            A = self.closed_loop_matrix()
            ns = A.shape[0]
            m = ns if self.spec.pzt else ns - 2     # without the PZT ε̇, ε_prev are idle
            A = A[:m, :m]
            rho = float(np.max(np.abs(np.linalg.eigvals(A))))
            if not rho < 1.0:
                raise BatchSpecError(f'closed loop spectral radius {rho:.6f}: expected < 1 '
                                     '(the loop does not settle)')
            Q = np.zeros((m, m))
            Q[:self.nx, :self.nx] = self.Q_energy
            P = scipy.linalg.solve_discrete_lyapunov(A.T, Q)
            self._P_tail = np.zeros((ns, ns))
            self._P_tail[:m, :m] = 0.5 * (P + P.T)
        return self._P_tail

    def tail_energy(self, final: np.ndarray) -> np.ndarray:
        """Σ_{k≥K} E_v(t_k) · dt [J·s] from the states at t_K (BatchResult.final)."""
        P = self.tail_matrix()
        return np.einsum('pi,ij,pj->p', final, P, final) * self.spec.dt
