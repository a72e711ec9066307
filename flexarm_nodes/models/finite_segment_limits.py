"""Hard stops and the motors' torque–speed line of a finite-segment arm, in the form the
implicit trapezoidal step of :mod:`flexarm_nodes.models.finite_segment_plant` needs.

Per internal step, at the predicted state (x_p, v_p) of the step:

- motor: τ_m = motor_torque(τ_c, v_p) (:mod:`flexarm_nodes.models.physical_limits`: the
  torque that drives a joint falls linearly to 0 at the no-load speed, braking keeps the
  full limit), held over the step;
- stops: a joint beyond its stop at x_p whose contact torque −k p − d v_p pushes it back
  (stop_torque's clip) is *active*: over the step the contact is the linear spring–damper
  τ_s = −k (x − x_stop) − d v, which the plant adds to the step's residual and its
  stiffness to the Newton matrix (M + h/2 (D + d) + h²/4 (K + k)), so the contact is as
  stable as the segment springs whatever k is.

Both only act near a stop or near the no-load speed. A guard matrix G over the predictor
[x_p; v_p; 1] gives one row per condition (x_i − max_i, min_i − x_i, s_i v_i − ω_i with
s_i = sign τ_c,i and ω_i = ω0_i (1 − |τ_c,i| / τ_max,i) the speed above which the command
is cut); all rows ≤ 0 means no limit acts, so the plant checks them with one product.
"""
from __future__ import annotations

import math

import numpy as np

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.finite_segment_spec import ArmSpec
from flexarm_nodes.models.physical_limits import (
    PhysicalLimits,
    motor_torque,
    stiffness_for_contact_frequency,
    stop_contact_frequency,
)

#: contact frequency bound: f_c <= Nyquist rate of the internal step / CONTACT_NYQUIST_FRACTION
#: (the rule the LTI plants use, models/lti_fields.py)
CONTACT_NYQUIST_FRACTION = 10.0
#: contact damping bound: d h / (2 J_c) <= this (the trapezoidal step then maps the contact's
#: damping to a decay per step of at least 1/3, never to the sign-flipping −1 of stiff dampers)
CONTACT_DAMPING_STEP = 0.5


def arm_limits(spec: ArmSpec) -> PhysicalLimits:
    """The PhysicalLimits of a robot file: each joint's `stops` (none if absent), its
    actuator's `torque_limit` and `no_load_speed` (inf if absent)."""
    inf = math.inf
    stops = [j.stops for j in spec.joints]
    return PhysicalLimits.build(
        len(spec.joints),
        position_min=[s.position[0] if s else -inf for s in stops],
        position_max=[s.position[1] if s else inf for s in stops],
        stop_stiffness=[s.stiffness if s else 0.0 for s in stops],
        stop_damping=[s.damping if s else 0.0 for s in stops],
        no_load_speed=[j.actuator.no_load_speed for j in spec.joints],
        torque_limit=[j.actuator.torque_limit for j in spec.joints])


def check_contacts(spec: ArmSpec, inertia: np.ndarray, step: float) -> None:
    """ConfigError naming `joints[i].stops.stiffness` / `.damping` if a stop's contact
    frequency √(k / J_c) / 2π exceeds a tenth of the Nyquist rate 1 / (2 h) or its damping
    d h / (2 J_c) exceeds CONTACT_DAMPING_STEP, with J_c [kg·m²] the inertia the joint shows
    at high frequency (1 / (M⁻¹)_ii, the elastic coordinates free: the smallest)."""
    f_max = 1.0 / (2.0 * step) / CONTACT_NYQUIST_FRACTION
    for i, j in enumerate(spec.joints):
        if j.stops is None:
            continue
        J = float(inertia[i])
        fc = float(stop_contact_frequency(j.stops.stiffness, J))
        where = f'{spec.source}: joints[{i}].stops'
        if fc > f_max:
            k_max = float(stiffness_for_contact_frequency(f_max, J))
            raise ConfigError(f'{where}.stiffness = {j.stops.stiffness:g}: contact frequency '
                              f'{fc:.0f} Hz on the {J:.3g} kg·m² joint must be <= {f_max:g} Hz '
                              f'(a tenth of the Nyquist rate of the {step * 1e3:g} ms step): '
                              f'expected <= {k_max:.4g} [N·m/rad]')
        d_max = CONTACT_DAMPING_STEP * 2.0 * J / step
        if j.stops.damping > d_max:
            raise ConfigError(f'{where}.damping = {j.stops.damping:g}: must be <= {d_max:.4g} '
                              f'(d h / 2J <= {CONTACT_DAMPING_STEP:g} on the {J:.3g} kg·m² '
                              f'joint with the {step * 1e3:g} ms step) [N·m·s/rad]')


class JointLimitTerms:
    """The stop and motor terms of one arm (n joints at velocity indices `act` of nv)."""

    def __init__(self, limits: PhysicalLimits, act: np.ndarray, nv: int) -> None:
        self.limits = limits
        self.act = np.asarray(act, dtype=int)
        self.nv = nv
        lo, hi = limits.position_min, limits.position_max
        self.lo = np.where(np.isfinite(lo), lo, 0.0)
        self.hi = np.where(np.isfinite(hi), hi, 0.0)
        self.has_lo = np.isfinite(lo)
        self.has_hi = np.isfinite(hi)
        self.k = limits.stop_stiffness.copy()
        self.d = limits.stop_damping.copy()
        self._motor = [i for i in range(len(self.act)) if math.isfinite(limits.no_load_speed[i])]
        rows = []
        for i, dof in enumerate(self.act):
            if self.has_hi[i]:
                rows.append((dof, 1.0, -self.hi[i]))
            if self.has_lo[i]:
                rows.append((dof, -1.0, self.lo[i]))
        self._n_stop_rows = len(rows)
        #: the guard rows of the motors (a slice of G)
        self.motor_rows = slice(len(rows), len(rows) + len(self._motor))
        self.G = np.zeros((len(rows) + len(self._motor), 2 * nv + 1))
        for r, (dof, sign, const) in enumerate(rows):
            self.G[r, dof] = sign
            self.G[r, -1] = const
        self.set_command(np.zeros(len(self.act)))

    def attach(self, buf: np.ndarray) -> None:
        """Keep the guard rows in `buf` (a view the plant multiplies together with its
        residual rows)."""
        buf[:] = self.G
        self.G = buf

    @property
    def active(self) -> bool:
        """True if the robot has any stop or torque–speed line (else the plant skips all)."""
        return self.G.shape[0] > 0

    def set_command(self, tau_c: np.ndarray) -> None:
        """Motor guard rows for the held command τ_c (clipped to the torque limit): the row
        of joint i is s_i v_i − ω_i (never > 0 for τ_c,i = 0)."""
        lim = self.limits
        base = self._n_stop_rows
        for r, i in enumerate(self._motor):
            row = self.G[base + r]
            dof = self.nv + int(self.act[i])
            t = float(tau_c[i])
            if t == 0.0:
                row[dof], row[-1] = 0.0, -1.0
                continue
            row[dof] = 1.0 if t > 0 else -1.0
            row[-1] = -float(lim.no_load_speed[i]) * (1.0 - abs(t) / float(lim.torque_limit[i]))

    def evaluate(self, x_p: np.ndarray, v_p: np.ndarray, tau_c: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(τ_m, code, x_stop) at the predicted state: the motor torque per joint [N·m],
        the contact per joint (+1 upper stop, −1 lower stop, 0 none) and the stop position
        of the active contacts [rad] (0 elsewhere)."""
        q = x_p[self.act]
        w = v_p[self.act]
        tau_m = motor_torque(tau_c, w, self.limits)
        p_hi = np.where(self.has_hi, q - self.hi, 0.0)
        p_lo = np.where(self.has_lo, self.lo - q, 0.0)
        push_hi = (p_hi > 0.0) & (-self.k * p_hi - self.d * w < 0.0)
        push_lo = (p_lo > 0.0) & (self.k * p_lo - self.d * w > 0.0)
        code = push_hi.astype(int) - push_lo.astype(int)
        x_stop = np.where(push_hi, self.hi, np.where(push_lo, self.lo, 0.0))
        return tau_m, code, x_stop
