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
                 highpass_hz: float = 0.2, static_strain=None) -> None:
        super().__init__(n_joints, n_pzt)
        self.n_gauges = int(n_gauges)
        self.gains = gain_matrix(gains, n_joints, n_gauges, 'strain_gains')
        if not highpass_hz >= 0:
            raise ControlConfigError(f'highpass_hz = {highpass_hz!r}: must be >= 0 Hz')
        self.highpass = HighPass(highpass_hz)
        self.static_strain = static_strain   # q -> ε_s(q) [µε], or None
        self._compensating = False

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
        return DampingOutput(self.gains @ delta, np.zeros(self.n_pzt))
