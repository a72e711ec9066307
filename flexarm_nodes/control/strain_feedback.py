"""Strain feedback to the joint velocities ([EAMPC] §2, eq. 1):

    ξ_j(t) = Σ_{i ∈ I_j} k_{j,i} δ_i(t)

on zero-mean strain δ. The static strain of a link under gravity changes with the
configuration, by hundreds of µε over one move of tudora3's forearm: a high-pass alone passes
that change (its frequency is the move's), and ξ then drives the joints with it — a feedback
that ran joint 3 away at up to 3 rad/s in-process. So, when a model of it is given,

    δ = HP(ε − ε_s(q))

removes the model's static strain ε_s(q) at the measured configuration first (`static_strain`,
evaluated through a ConfigurationModel), and the first-order high-pass with cutoff
`highpass_hz` removes what the model misses (gauge offsets). The index sets I_j are the
non-zero entries of the gain matrix k (n_joints × n_gauges) [rad/s/µε].

Gain schedule (beyond [EAMPC], which tunes fixed gains around the configuration where joint j
controls plane i best and moves near it). How joint j's motion acts on the vibration gauge i
sees changes with the configuration, and on tudora3 it changes *sign*: with the forearm
folded, joint 1's leverage on plane 1 flips as q2 passes ≈ −1.3 rad. There a fixed gain is
positive feedback, and the strain loop rings up to the gauges' limit (bench/soak.py saw ξ
at ±4.7 rad/s, clipped by the controller to its ±0.5 bound, for 10 s at a time). So, given
the model's coupling S(q) (`LinearModel.strain_per_acceleration`: gauge strain per joint
acceleration, by reciprocity also the joint's leverage on that vibration),

    ξ_j = Σ_i k_ji σ_ji(q) δ_i,   σ_ji(q) = clip(s_ji(q) / taper, −1, 1),
    s_ji(q) = S_ij(q) / S_ij(q_tune)

with q_tune the configuration the gains were tuned at (`strain_gain_pose`, default 0): the
tuned gain where the coupling is at least `taper` of its tuned value with the same sign, its
negative where it flipped, and a linear fade through zero where the joint has no leverage
(feeding strain back there only moves the joint). The loop gain k·σ·s never turns positive.
Pairs whose coupling is zero at q_tune are not scheduled (σ = 1). Until the configuration is
known, a scheduled law outputs ξ = 0 (the sign of its feedback is not).
"""
from __future__ import annotations

import numpy as np

from flexarm_nodes.control.damping import DampingInput, DampingLaw, DampingOutput
from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.filters import HighPass


def gain_matrix(values, n_rows: int, n_cols: int, what: str) -> np.ndarray:
    """A row-major flat list (or matrix) as an (n_rows, n_cols) finite array."""
    a = np.asarray(values, dtype=float)
    if a.size != n_rows * n_cols:
        raise ControlConfigError(f'{what}: expected {n_rows}x{n_cols} = {n_rows * n_cols} '
                                 f'values (row-major), got {a.size}')
    if not np.all(np.isfinite(a)):
        raise ControlConfigError(f'{what}: values must be finite')
    return a.reshape(n_rows, n_cols).copy()


class StrainFeedback(DampingLaw):
    """ξ = k · highpass(strain) (module docstring)."""

    name = 'strain_feedback'
    uses_xi = True

    def __init__(self, gains, n_joints: int, n_gauges: int, n_pzt: int = 0,
                 highpass_hz: float = 0.2, static_strain=None, coupling=None,
                 tune_pose=None, taper: float = 0.2) -> None:
        super().__init__(n_joints, n_pzt)
        self.n_gauges = int(n_gauges)
        self.gains = gain_matrix(gains, n_joints, n_gauges, 'strain_gains')
        if not highpass_hz >= 0:
            raise ControlConfigError(f'highpass_hz = {highpass_hz!r}: must be >= 0 Hz')
        self.highpass = HighPass(highpass_hz)
        self.static_strain = static_strain   # q -> ε_s(q) [µε], or None
        self._compensating = False
        self.coupling = coupling             # q -> S(q) (n_gauges x n_joints, flat), or None
        if coupling is not None:
            if not 0 < taper <= 1:
                raise ControlConfigError(f'strain_gain_taper = {taper!r}: must be in (0, 1]')
            q_tune = np.zeros(n_joints) if tune_pose is None or not len(tune_pose) \
                else np.asarray(tune_pose, dtype=float)
            if q_tune.shape != (n_joints,) or not np.all(np.isfinite(q_tune)):
                raise ControlConfigError(f'strain_gain_pose = {list(np.ravel(tune_pose))}: '
                                         f'expected {n_joints} finite joint angles [rad]')
            ref = self._coupling_at(q_tune)
            self._scheduled = np.abs(ref) > 1e-9 * max(float(np.abs(ref).max()), 1e-300)
            self._ref = np.where(self._scheduled, ref, 1.0)
            self.taper = float(taper)

    @property
    def needs_joints(self) -> bool:
        return self.static_strain is not None or self.coupling is not None

    def _coupling_at(self, q) -> np.ndarray:
        """S(q) as (n_joints, n_gauges), the gains' layout."""
        return np.asarray(self.coupling(q), dtype=float).reshape(self.n_gauges,
                                                                 self.n_joints).T

    def schedule(self, q) -> np.ndarray:
        """σ(q), (n_joints, n_gauges): the factor on each gain at configuration q."""
        s = self._coupling_at(q) / self._ref
        return np.where(self._scheduled, np.clip(s / self.taper, -1.0, 1.0), 1.0)

    def set_gains(self, gains) -> None:
        self.gains = gain_matrix(gains, self.n_joints, self.n_gauges, 'strain_gains')

    def reset(self) -> None:
        self.highpass.reset()
        self._compensating = False

    def step(self, t: float, dt: float, inp: DampingInput) -> DampingOutput:
        if inp.strain is None:
            return self.zero()
        strain = inp.strain
        if self.static_strain is not None and inp.joints is not None:
            if not self._compensating:
                # the configuration is known from now on (a damping node that joined before
                # its first joint_states ran on the high-pass alone): restart the filter on
                # the compensated strain, so the step of ε_s is never passed on as a kick
                self._compensating = True
                self.highpass.reset()
            strain = strain - self.static_strain(inp.joints)
        delta = self.highpass.step(strain, dt)
        if self.coupling is None:
            return DampingOutput(self.gains @ delta, np.zeros(self.n_pzt))
        if inp.joints is None:
            return self.zero()
        return DampingOutput((self.gains * self.schedule(inp.joints)) @ delta,
                             np.zeros(self.n_pzt))
