"""Hard stops and the motors' torque–speed line of a finite-segment arm, in the form the
implicit trapezoidal step of :mod:`flexarm_nodes.models.finite_segment_plant` needs.

Each joint is in one *region* of its piecewise-linear limit laws, kept from step to step:

- stop: free, or pressed against its upper / lower stop. While pressed the contact is the
  linear spring–damper τ_s = −k (x − x_stop) − d v, which the plant adds to the step's
  residual and its stiffness and damping to the Newton matrix (M + h/2 (D + d) + h²/4 (K + k)),
  so the contact is as stable as the segment springs whatever k is;
- motor: the command τ_c is applied as it is, or (driving faster than ω_i = ω0 (1 − |τ_c| /
  τ_max)) cut by the torque–speed line, evaluated at each step's predicted speed
  (physical_limits.motor_torque).

A guard matrix G over the predictor [x_p; v_p; 1] holds, per joint, the linear conditions for
leaving its region (free: x − max, min − x; pressed upper: max − x (left the stop) and
−k (x − max) − d v (the contact would pull); motor: s v − ω_i, s = sign τ_c, or its negative
while cut). All rows ≤ 0 means no region changes, so the plant checks one product per step and
evaluates the laws only when a row turns positive or a motor is being cut.
"""
from __future__ import annotations

import math

import numpy as np

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.finite_segment_spec import ArmSpec
from flexarm_nodes.models.physical_limits import (
    PhysicalLimits,
    motor_torque_scalar,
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
    """The region state, guard rows and limit torques of one arm's joints (n joints at
    velocity indices `act` of nv coordinates)."""

    def __init__(self, limits: PhysicalLimits, act: np.ndarray, nv: int) -> None:
        self.limits = limits
        self.nv = nv
        n = len(act)
        self.dof = [int(a) for a in act]
        self.lo = [float(x) for x in limits.position_min]
        self.hi = [float(x) for x in limits.position_max]
        self.k = [float(x) for x in limits.stop_stiffness]
        self.d = [float(x) for x in limits.stop_damping]
        self.w0 = [float(x) for x in limits.no_load_speed]
        self.tmax = [float(x) for x in limits.torque_limit]
        stops = [i for i in range(n) if math.isfinite(self.lo[i]) or math.isfinite(self.hi[i])]
        self.motors = [i for i in range(n) if math.isfinite(self.w0[i])]
        self._row_stop = {i: 2 * r for r, i in enumerate(stops)}
        self._row_motor = {i: 2 * len(stops) + r for r, i in enumerate(self.motors)}
        self.G = np.zeros((2 * len(stops) + len(self.motors), 2 * nv + 1))
        #: the guard rows of the motors (a slice of G)
        self.motor_rows = slice(2 * len(stops), self.G.shape[0])
        self.code = [0] * n           # +1 pressed on the upper stop, −1 lower, 0 free
        self.cut = [False] * n        # motor torque cut by the torque–speed line
        self.tau_c = [0.0] * n
        self.tau_m = [0.0] * n
        self.reset()

    def reset(self) -> None:
        """Every joint free, zero command."""
        for i in self._row_stop:
            self.code[i] = 0
            self._stop_rows(i)
        self.set_command(np.zeros(len(self.dof)))

    def attach(self, buf: np.ndarray) -> None:
        """Keep the guard rows in `buf` (a view the plant multiplies together with its
        residual rows)."""
        buf[:] = self.G
        self.G = buf

    @property
    def active(self) -> bool:
        """True if the robot has any stop or torque–speed line (else the plant skips all)."""
        return self.G.shape[0] > 0

    @property
    def cutting(self) -> bool:
        """True while some motor torque is cut by its torque–speed line."""
        return any(self.cut)

    def x_stop(self, i: int) -> float:
        """Stop position of joint i's active contact [rad] (0 if free)."""
        c = self.code[i]
        return self.hi[i] if c > 0 else self.lo[i] if c < 0 else 0.0

    # ---------------------------------------------------------------- guard rows
    def _stop_rows(self, i: int) -> None:
        r, dof, nv = self._row_stop[i], self.dof[i], self.nv
        G = self.G
        G[r:r + 2] = 0.0
        c, k, d = self.code[i], self.k[i], self.d[i]
        if c == 0:                       # enter: x > max, x < min (never without a stop)
            G[r, -1] = G[r + 1, -1] = -1.0
            if math.isfinite(self.hi[i]):
                G[r, dof], G[r, -1] = 1.0, -self.hi[i]
            if math.isfinite(self.lo[i]):
                G[r + 1, dof], G[r + 1, -1] = -1.0, self.lo[i]
        elif c > 0:                      # leave the upper stop: x < max, or it would pull
            G[r, dof], G[r, -1] = -1.0, self.hi[i]
            G[r + 1, dof], G[r + 1, nv + dof], G[r + 1, -1] = -k, -d, k * self.hi[i]
        else:                            # leave the lower stop: x > min, or it would pull
            G[r, dof], G[r, -1] = 1.0, -self.lo[i]
            G[r + 1, dof], G[r + 1, nv + dof], G[r + 1, -1] = k, d, -k * self.lo[i]

    def _motor_row(self, i: int) -> None:
        row = self.G[self._row_motor[i]]
        dof = self.nv + self.dof[i]
        t = self.tau_c[i]
        if t == 0.0:
            row[dof], row[-1] = 0.0, -1.0
            return
        s = 1.0 if t > 0 else -1.0
        thr = self.w0[i] * (1.0 - abs(t) / self.tmax[i])
        sign = -1.0 if self.cut[i] else 1.0
        row[dof], row[-1] = sign * s, -sign * thr

    def set_command(self, tau_c: np.ndarray, v: np.ndarray | None = None) -> bool:
        """A new held command (clipped to the torque limits): applied as it is until a guard
        row says a motor is cut. True if the torque–speed line cuts it at the speeds
        v [rad/s over all coordinates] (then evaluate `motor`)."""
        self.tau_c = tau = tau_c.tolist()
        self.tau_m = list(tau)
        cut = False
        for i in self.motors:
            self.cut[i] = False
            self._motor_row(i)
            if v is not None and tau[i] != 0.0:
                w = float(v[self.dof[i]]) * (1.0 if tau[i] > 0 else -1.0)
                cut = cut or w > self.w0[i] * (1.0 - abs(tau[i]) / self.tmax[i])
        return cut

    # ---------------------------------------------------------------- laws
    def motor(self, i: int, w: float) -> float:
        """physical_limits.motor_torque for joint i's command at speed w [rad/s]."""
        return motor_torque_scalar(self.tau_c[i], w, self.tmax[i], self.w0[i])

    def update(self, x_p: np.ndarray, v_p: np.ndarray) -> bool:
        """Regions and motor torques at the predicted state; True if a stop contact changed
        (the plant then rebuilds its residual rows and Newton matrix)."""
        changed = False
        for i, dof in enumerate(self.dof):
            q, w = float(x_p[dof]), float(v_p[dof])
            if i in self._row_stop:
                k, d = self.k[i], self.d[i]
                c = 0
                p_hi, p_lo = q - self.hi[i], self.lo[i] - q
                if p_hi > 0.0 and -k * p_hi - d * w < 0.0:
                    c = 1
                elif p_lo > 0.0 and k * p_lo - d * w > 0.0:
                    c = -1
                if c != self.code[i]:
                    self.code[i] = c
                    self._stop_rows(i)
                    changed = True
            if i in self._row_motor:
                tm = self.motor(i, w)
                self.tau_m[i] = tm
                cut = tm != self.tau_c[i]
                if cut != self.cut[i]:
                    self.cut[i] = cut
                    self._motor_row(i)
        return changed
