"""Model-based controllability of vibrations from the linearised plant (beyond [EAMPC]).

The geometric metric f_ji = |z_j·n_i| ignores inertia downstream of a plane: with TUDORA's
forearm bent, yaw accelerates the forearm sideways and loads link 1 in plane 1 even at
q2 = −π/2, where |cos q2| = 0. The model-based metric asks the dynamics instead: how much
strain does a unit acceleration of joint j produce at the gauge of plane i, quasi-statically,

    M_ee η̈ + D_ee η̇ + K_ee η = G a   ⇒   S(q) = C_ε,e K_ee⁻¹ G   [µε/(rad/s²)]

(velocity-controlled joints act through their acceleration, LinearModel.joint_accel_form).
The reciprocity of collocated input/output makes S also the joint's leverage on that
vibration. Normalised per pair by its largest magnitude over the box, s_ji = S_ij / max|S_ij|.

Two cost forms:
- ``abs`` (like eq. 20): c_C = Σ (1 − sqrt(s_ji² + ε)).
- ``signed`` (default): c_C = Σ (1 − s_ji), with the sign fixed so that s = +1 at the best
  configuration. The strain-feedback gains k_ji of eq. (1) are tuned there and keep their
  sign, so a configuration where the coupling has flipped is worse than one without
  coupling; this also removes the saddle of |cos q2| at −π/2 (the planner leaves it towards
  the side where the damping law works).

S is tabulated on a grid over joints 2..N (joint 1 is about the gravity axis, so nothing
depends on q1) and fitted by least squares with a tensor trigonometric polynomial of degree 2
per joint (mass-matrix entries of a revolute chain are such polynomials; gravity's geometric
stiffness adds a little), which keeps the NLP's derivatives cheap and exact; the fit error
is reported (``fit_error``). ``interpolation='bspline'`` uses a CasADi B-spline through the
table instead (exact at the nodes, ~3× slower solves). Magnitudes are normalised by the
largest |S| in the box, signs by S at the reference configuration (default q = 0, where
the damping gains are tuned). Pairs follow
:func:`flexarm_nodes.planning.controllability.pairs_from_samples`
(drop pairs with max |s| < 0.05 everywhere, drop planes some joint always drives with
|s| > 0.5).
"""
from __future__ import annotations

from dataclasses import dataclass

import casadi as ca
import numpy as np

from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.planning.controllability import pairs_from_samples
from flexarm_nodes.planning.errors import PlanningConfigError
from flexarm_nodes.planning.settings import MpcSettings

ZERO_BELOW = 0.05
FULL_ABOVE = 0.5


def strain_per_acceleration(lin: LinearModel) -> np.ndarray:
    """S[g, j] = C_ε,e K_ee⁻¹ G [µε/(rad/s²)] (quasi-static gauge strain per joint accel;
    :meth:`LinearModel.strain_per_acceleration`)."""
    return lin.strain_per_acceleration()


@dataclass
class ModelMetric:
    """Tabulated, normalised S over a (q2, …, qN) grid.

    grids: one 1-D grid per tabulated joint (joints 2..N) [rad].
    S: (n_grid..., P, N) normalised metric s (signed, +1 at the best configuration).
    pairs: (joint, plane) index pairs entering c_C. form: 'signed' or 'abs'.
    """

    grids: tuple[np.ndarray, ...]
    S: np.ndarray
    pairs: tuple[tuple[int, int], ...]
    eps: float
    form: str = 'signed'
    interpolation: str = 'fourier'

    @classmethod
    def from_plant(cls, plant, settings: MpcSettings, points: int = 21,
                   form: str = 'signed', reference_q=None,
                   interpolation: str = 'fourier') -> ModelMetric:
        """Tabulate from ``plant.linearize(q)`` on `points` per joint over the box."""
        return cls.from_linearize(plant.linearize, settings, points, form, reference_q,
                                  interpolation)

    @classmethod
    def from_linearize(cls, linearize, settings: MpcSettings, points: int = 21,
                       form: str = 'signed', reference_q=None,
                       interpolation: str = 'fourier') -> ModelMetric:
        n = settings.n
        if n < 2:
            raise PlanningConfigError('the model metric needs at least 2 joints')
        if form not in ('signed', 'abs'):
            raise PlanningConfigError(f'model metric form {form!r}: expected signed or abs')
        grids = tuple(np.linspace(settings.x_min[j], settings.x_max[j], points)
                      for j in range(1, n))
        mesh = np.meshgrid(*grids, indexing='ij')
        flat = np.stack([m.ravel() for m in mesh], axis=1)
        table = []
        for rest in flat:
            q = np.concatenate([[0.0], rest])
            table.append(strain_per_acceleration(linearize(q)))
        raw = np.array(table)                                  # (G, P, N)
        ref = np.zeros(n) if reference_q is None else np.asarray(reference_q, float)
        sign = np.sign(strain_per_acceleration(linearize(ref)))
        sign = np.where(sign == 0, 1.0, sign)
        peak = np.max(np.abs(raw), axis=0)
        scale = np.where(peak > 0, peak, 1.0) * sign           # s(ref) > 0
        norm = raw / scale[None]
        pairs = pairs_from_samples(np.abs(norm).transpose(0, 2, 1), ZERO_BELOW, FULL_ABOVE)
        shape = tuple(g.size for g in grids) + raw.shape[1:]
        if interpolation not in ('fourier', 'bspline'):
            raise PlanningConfigError(
                f'model metric interpolation {interpolation!r}: expected fourier or bspline')
        return cls(grids, norm.reshape(shape), pairs, settings.eps, form, interpolation)

    # ------------------------------------------------------------------ fit
    @staticmethod
    def _basis(angles):
        """Tensor basis Π_j {1, cos q_j, sin q_j, cos 2q_j, sin 2q_j} (numpy or CasADi)."""
        cos, sin = (ca.cos, ca.sin) if isinstance(angles[0], (ca.SX, ca.MX)) else \
            (np.cos, np.sin)
        terms = [1.0]
        for a in angles:
            one = [1.0, cos(a), sin(a), cos(2 * a), sin(2 * a)]
            terms = [t * o for t in terms for o in one]
        return terms

    def fit(self, i: int, j: int) -> tuple[np.ndarray, float]:
        """Least-squares coefficients of s_ji over the grid and the max abs fit error."""
        mesh = np.meshgrid(*self.grids, indexing='ij')
        angles = [m.ravel() for m in mesh]
        A = np.stack([np.broadcast_to(t, angles[0].shape) for t in self._basis(angles)],
                     axis=1)
        y = self.S[..., i, j].ravel()
        coef, *_ = np.linalg.lstsq(A, y, rcond=None)
        return coef, float(np.max(np.abs(A @ coef - y)))

    @property
    def fit_error(self) -> float:
        """Worst |fit − table| over the selected pairs (fourier interpolation)."""
        return max((self.fit(i, j)[1] for j, i in self.pairs), default=0.0)

    def function(self) -> ca.Function:
        """c_C(q) as a CasADi Function (B-spline interpolation, exact derivatives)."""
        n = len(self.grids) + 1
        q = ca.SX.sym('q', n)
        rest = q[1:]
        cost = ca.SX(0)
        for j, i in self.pairs:
            if self.interpolation == 'bspline':
                values = self.S[..., i, j].ravel(order='F')
                interp = ca.interpolant(f's_{j}_{i}', 'bspline', list(self.grids), values)
                s = interp(rest)
            else:
                coef, _ = self.fit(i, j)
                terms = self._basis([rest[k] for k in range(n - 1)])
                s = sum(float(c) * t for c, t in zip(coef, terms) if c != 0.0)
            cost = cost + (1 - s if self.form == 'signed' else 1 - ca.sqrt(s * s + self.eps))
        return ca.Function('c_C_model', [q], [cost], ['q'], ['c_C'])

    def value(self, q) -> np.ndarray:
        """Normalised metric s (P, N) at q by multilinear interpolation (for reporting)."""
        from scipy.interpolate import RegularGridInterpolator

        q = np.asarray(q, float)
        out = np.zeros(self.S.shape[-2:])
        for i in range(out.shape[0]):
            for j in range(out.shape[1]):
                f = RegularGridInterpolator(self.grids, self.S[..., i, j])
                out[i, j] = float(f(q[1:][None, :])[0])
        return out
