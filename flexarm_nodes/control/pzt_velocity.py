"""L-type PZT velocity feedback ([OptPZT] §2, eq. 5, after Sun et al.):

    V = −k · ε̇,   |V| ≤ V_max

with ε̇ the strain rate of the collocated gauge from a filtered differentiator
s / (τ_d s + 1), τ_d = 1/(2π f_d). k is an (n_pzt × n_gauges) gain matrix [V·s/µε]; for a
collocated patch/gauge pair the sign that damps follows from the model (see
`collocated_sign`).
"""
from __future__ import annotations

import numpy as np

from flexarm_nodes.control.damping import DampingInput, DampingLaw, DampingOutput
from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.filters import FilteredDifferentiator
from flexarm_nodes.control.strain_feedback import gain_matrix
from flexarm_nodes.models.linear import LinearModel


def collocated_sign(lm: LinearModel, pzt: int = 0, gauge: int = 0) -> float:
    """+1 if V = −k ε̇ with k > 0 removes energy for this patch/gauge pair, else −1.

    Power into the structure from the patch is V · (b_Vᵀ ż); with ε = c ż-map, the law damps
    if the projections of c and b_V on the first clamped mode have the same sign.
    """
    e = lm.elastic
    _, phi = lm.clamped_modes()
    b = lm.B[e, lm.n_joints + pzt] @ phi[:, 0]
    c = lm.C_strain[gauge, e] @ phi[:, 0]
    return 1.0 if b * c >= 0 else -1.0


class PztVelocityFeedback(DampingLaw):
    """V = clip(−k ε̇, ±V_max) (module docstring)."""

    name = 'pzt_velocity'
    uses_pzt = True

    def __init__(self, gains, n_pzt: int, n_gauges: int, n_joints: int = 0,
                 voltage_limit: float = 150.0, derivative_cutoff_hz: float = 50.0) -> None:
        super().__init__(n_joints, n_pzt)
        self.n_gauges = int(n_gauges)
        self.gains = gain_matrix(gains, n_pzt, n_gauges, 'pzt_gains')
        if not voltage_limit > 0:
            raise ControlConfigError(f'voltage_limit = {voltage_limit!r}: must be > 0 V')
        if not derivative_cutoff_hz > 0:
            raise ControlConfigError(f'derivative_cutoff_hz = {derivative_cutoff_hz!r}: '
                                     'must be > 0 Hz')
        self.voltage_limit = float(voltage_limit)
        self.diff = FilteredDifferentiator(derivative_cutoff_hz)
        self.saturated_steps = 0

    def set_gains(self, gains) -> None:
        self.gains = gain_matrix(gains, self.n_pzt, self.n_gauges, 'pzt_gains')

    def reset(self) -> None:
        self.diff.reset()
        self.saturated_steps = 0

    def step(self, t: float, dt: float, inp: DampingInput) -> DampingOutput:
        if inp.strain is None:
            return self.zero()
        rate = self.diff.step(inp.strain, dt)
        v = -self.gains @ rate
        if np.any(np.abs(v) > self.voltage_limit):
            self.saturated_steps += 1
        return DampingOutput(np.zeros(self.n_joints),
                             np.clip(v, -self.voltage_limit, self.voltage_limit))
