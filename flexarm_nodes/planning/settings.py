"""MPC settings ([EAMPC] Table 1 defaults)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from flexarm_nodes.parameters import field_range, nonempty, param
from flexarm_nodes.planning.errors import PlanningConfigError

SOLVERS = ('sqp', 'fatrop', 'ipopt')
TERMINALS = ('l1', 'hard', 'none')
METRICS = ('geometric', 'model')


@dataclass(frozen=True)
class MpcSettings:
    """Settings of :class:`flexarm_nodes.planning.mpc.MpcPlanner`; defaults = [EAMPC] Table 1.

    Vectors have one entry per actuated joint (length N = len(x_min)); a scalar, or a vector
    with all entries equal, in ``u_max``/``a_max``/``Q``/``R`` applies to every joint.
    """

    horizon: int = field(default=80, metadata=param(
        'number of control intervals K', '', low=2, high=1000, read_only=True))
    """K: number of control intervals (planning horizon K·dt = 4 s)."""
    dt: float = field(default=0.05, metadata=param(
        'planning period and grid step Δt', 's', low=0.005, high=1.0, read_only=True))
    """Δt [s]: grid step of eq. (4) and the replanning period."""
    x_min: tuple[float, ...] = field(default=(-3.0, -4.0, -2.6), metadata=param(
        "lower joint-angle bound x_min (Table 1 defaults are tudora3's)", 'rad',
        read_only=True, check=nonempty))
    """x_min [rad]: lower box bound of the joint angles, eq. (3)."""
    x_max: tuple[float, ...] = field(default=(3.0, 0.8, 2.6), metadata=param(
        'upper joint-angle bound x_max', 'rad', read_only=True, check=nonempty))
    """x_max [rad]: upper box bound of the joint angles, eq. (3)."""
    u_max: tuple[float, ...] = field(default=(0.5, 0.5, 0.5), metadata=param(
        'velocity bound |u| ≤ u_max (all joints)', 'rad/s', low=1e-3, high=10.0,
        read_only=True, uniform=True))
    """u_max [rad/s]: |u_k| ≤ u_max (symmetric velocity bound, eq. 3)."""
    a_max: tuple[float, ...] = field(default=(1.0, 1.0, 1.0), metadata=param(
        'acceleration bound |Δu|/Δt ≤ a_max (all joints)', 'rad/s²', low=1e-3, high=100.0,
        read_only=True, uniform=True))
    """a_max [rad/s²]: |u_k − u_{k−1}|/Δt ≤ a_max (eq. 6); u_{−1} = previous u_0."""
    alpha: float = field(default=1.0, metadata=param(
        'weight α of c_Q in c_Q(α + β c_C)', '', low=0.0, high=1e3, read_only=True))
    """α ≥ 0: weight of c_Q in c = c_Q(α + β c_C), eq. (14)."""
    beta: float = field(default=1.5, metadata=param(
        'controllability weight β (0 = conventional planner)', '', low=0.0, high=1e3))
    """β ≥ 0: weight of the controllability cost; 0 gives the conventional planner."""
    eps: float = field(default=0.001, metadata=param(
        'smoothing ε of |·| ≈ sqrt(·² + ε)', '', low=1e-9, high=1.0, read_only=True))
    """ε > 0: smoothing of |·| ≈ sqrt(·² + ε), eq. (20)."""
    Q: tuple[float, ...] = (1.0, 1.0, 1.0)
    """diag(Q): set-point weight of c_Q = (x − x_f)ᵀQ(x − x_f), eq. (13)."""
    R: tuple[float, ...] = (1.0, 1.0, 1.0)
    """diag(R) [s²/rad²·…]: control weight of c_R = uᵀRu, eq. (16)."""
    terminal: str = field(default='l1', metadata=param(
        'terminal treatment (l1: exact penalty, hard: x_K = x_f, none)', choices=TERMINALS,
        read_only=True))
    """Terminal treatment: 'l1' exact L1 penalty w·|x_K − x_f|₁ (always feasible, equals the
    hard constraint x_K = x_f of eq. 18 whenever that is feasible and w exceeds its
    multipliers), 'hard' eq. (18) itself, 'none' no terminal term."""
    terminal_weight: float = field(default=1000.0, metadata=param(
        'weight w of the L1 terminal penalty', '', low=1e-3, high=1e9, read_only=True))
    """w: weight of the exact L1 terminal penalty (must exceed |λ| of eq. 18)."""
    metric: str = field(default='geometric', metadata=param(
        'controllability metric', choices=METRICS, read_only=True))
    """Controllability metric: 'geometric' (eq. 9 by forward kinematics) or 'model'
    (modal participation of joint accelerations from the linearised plant)."""
    pairs: tuple[tuple[int, int], ...] | None = None
    """(joint, plane/mode) index pairs entering c_C; None selects them automatically."""
    solver: str = field(default='sqp', metadata=param(
        'solver: sqp (real-time SQP), fatrop or ipopt (NLP)', choices=SOLVERS,
        read_only=True))
    """'sqp' (real-time SQP: one convex banded QP per sample by a compiled interior point,
    warm-started; terminal 'hard' or clearance spheres fall back to fatrop), 'fatrop'
    (structure-exploiting interior point on the NLP, stage-wise layout) or 'ipopt'
    (paper-faithful: IPOPT, MUMPS, same formulation)."""
    tol: float = field(default=1e-3, metadata=param(
        'solver tolerance', '', low=1e-12, high=1.0, read_only=True))
    """Solver convergence tolerance (paper: 0.001)."""
    max_iter: int = field(default=25, metadata=param(
        'solver iteration limit', 'iterations', low=1, high=10000, read_only=True))
    """Iteration limit per solve (paper: 25); the iterate is used if the limit is hit."""
    clearance: tuple[tuple[float, ...], ...] = field(default=())
    """Optional clearance constraints (5d): spheres (cx, cy, cz, r) [m] the arm tip must stay
    outside of, from forward kinematics; empty = none."""

    def __post_init__(self) -> None:
        n = len(self.x_min)
        for name in ('x_max', 'u_max', 'a_max', 'Q', 'R'):
            value = getattr(self, name)
            if isinstance(value, (int, float)):
                object.__setattr__(self, name, (float(value),) * n)
        for name in ('x_min', 'x_max', 'u_max', 'a_max', 'Q', 'R'):
            value = tuple(float(v) for v in getattr(self, name))
            if name not in ('x_min', 'x_max') and len(value) != n and len(set(value)) == 1:
                value = (value[0],) * n   # a uniform vector applies to every joint
            object.__setattr__(self, name, value)
            if len(value) != n:
                raise PlanningConfigError(
                    f'MpcSettings.{name}: expected {n} values (one per joint), got {len(value)}')
            if not all(math.isfinite(v) for v in value):
                raise PlanningConfigError(f'MpcSettings.{name} = {value}: must be finite')
        if any(lo >= hi for lo, hi in zip(self.x_min, self.x_max)):
            raise PlanningConfigError(
                f'MpcSettings: x_min {self.x_min} must be below x_max {self.x_max}')
        for name in ('u_max', 'a_max'):
            if any(v <= 0 for v in getattr(self, name)):
                raise PlanningConfigError(f'MpcSettings.{name} must be > 0')
        if any(v < 0 for v in self.Q + self.R):
            raise PlanningConfigError('MpcSettings: Q and R must be ≥ 0')
        lo, hi = field_range(MpcSettings, 'horizon')
        if not (isinstance(self.horizon, int) and lo <= self.horizon <= hi):
            raise PlanningConfigError(
                f'MpcSettings.horizon = {self.horizon!r}: in [{lo:g}, {hi:g}]')
        checks = (('dt', self.dt > 0), ('alpha', self.alpha >= 0), ('beta', self.beta >= 0),
                  ('eps', self.eps > 0), ('terminal_weight', self.terminal_weight > 0),
                  ('tol', self.tol > 0), ('max_iter', self.max_iter >= 1))
        for name, ok in checks:
            if not ok or not math.isfinite(float(getattr(self, name))):
                raise PlanningConfigError(
                    f'MpcSettings.{name} = {getattr(self, name)!r}: out of range')
        for name, value, allowed in (('terminal', self.terminal, TERMINALS),
                                     ('metric', self.metric, METRICS),
                                     ('solver', self.solver, SOLVERS)):
            if value not in allowed:
                raise PlanningConfigError(
                    f'MpcSettings.{name} = {value!r}: expected one of {", ".join(allowed)}')
        for sphere in self.clearance:
            if len(sphere) != 4 or sphere[3] <= 0:
                raise PlanningConfigError(
                    f'MpcSettings.clearance entry {sphere!r}: expected (cx, cy, cz, r>0)')

    @property
    def n(self) -> int:
        """N: number of actuated joints."""
        return len(self.x_min)

    def with_(self, **changes) -> MpcSettings:
        """A copy with some fields changed (validated)."""
        return replace(self, **changes)
