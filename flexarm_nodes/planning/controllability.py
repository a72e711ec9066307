"""Geometric controllability of vibrations by symbolic forward kinematics ([EAMPC] §3.2).

For actuated joint j with world axis z_j(q) and vibration plane i with world normal n_i(q)
(the elastic joint's axis in :class:`~flexarm_nodes.models.kinematics.Chain`):

    f_ji(q) = |z_j(q)ᵀ n_i(q)|                                   (eq. 9)
    c_C(q)  = Σ_(j,i)∈P (1 − f_ji(q)),   |s| ≈ sqrt(s² + ε)       (eq. 12, smoothed as eq. 20)

The pair set P follows the paper's reduction (§4.1): a pair whose f_ji is identically 0 (the
joint never acts on the plane, e.g. downstream or orthogonal axes) is dropped, and a plane
that some joint always controls fully (f_ji ≡ 1, like joint 3 on plane 2 of TUDORA) drops out
altogether. For tudora3 this leaves P = {(1, 1)} and c_C = 1 − sqrt(cos² q2 + ε) (eq. 20).
The classification samples q uniformly in the box limits; an explicit pair list overrides it.
"""
from __future__ import annotations

from collections.abc import Sequence

import casadi as ca
import numpy as np

from flexarm_nodes.models.kinematics import Chain, geometric_controllability
from flexarm_nodes.planning.errors import PlanningConfigError

#: f_ji below this everywhere → the pair is dropped; above 1 − this everywhere → plane dropped
PAIR_TOLERANCE = 1e-6


def _rpy_matrix_sx(rpy) -> ca.DM:
    r, p, y = (float(v) for v in rpy)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return ca.DM([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                  [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                  [-sp, cp * sr, cp * cr]])


def _axis_angle_sx(axis, angle):
    """Rodrigues' rotation about the unit `axis` by symbolic `angle`."""
    k = np.asarray(axis, dtype=float)
    k = k / np.linalg.norm(k)
    Kx = ca.DM([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return ca.DM.eye(3) + ca.sin(angle) * Kx + (1 - ca.cos(angle)) * (Kx @ Kx)


def symbolic_world_axes(chain: Chain, q) -> dict[str, ca.SX]:
    """World-frame unit axis of every chain joint as CasADi expressions of q (elastic at 0).

    Mirrors :func:`flexarm_nodes.models.kinematics.world_axes`: R ← R·R_rpy(origin), axis
    = R·a, and R ← R·Rot(a, q_j) after every actuated joint.
    """
    R = ca.SX.eye(3)
    out = {}
    k = 0
    for joint in chain.joints:
        R = R @ _rpy_matrix_sx(joint.rpy)
        out[joint.name] = R @ ca.DM(np.asarray(joint.axis, dtype=float))
        if joint.kind == 'actuated':
            R = R @ _axis_angle_sx(joint.axis, q[k])
            k += 1
    return out


def select_pairs(chain: Chain, x_min: Sequence[float], x_max: Sequence[float],
                 samples: int = 256, seed: int = 0) -> tuple[tuple[int, int], ...]:
    """Pairs (joint index j, plane index i) that enter c_C (see module docstring).

    Samples `samples` configurations uniformly in [x_min, x_max] (plus the box centre).
    """
    lo, hi = np.asarray(x_min, float), np.asarray(x_max, float)
    rng = np.random.default_rng(seed)
    qs = np.vstack([0.5 * (lo + hi), lo + (hi - lo) * rng.random((samples, lo.size))])
    F = np.stack([geometric_controllability(chain, q) for q in qs])  # (S, N, P)
    return pairs_from_samples(F, PAIR_TOLERANCE, 1.0 - PAIR_TOLERANCE)


def pairs_from_samples(F: np.ndarray, zero_below: float,
                       full_above: float) -> tuple[tuple[int, int], ...]:
    """Classify sampled metrics F (S, N, P): drop pairs with max f < zero_below and planes
    where some joint has min f > full_above."""
    pairs = []
    for i in range(F.shape[2]):
        if np.any(F[:, :, i].min(axis=0) > full_above):
            continue
        for j in range(F.shape[1]):
            if F[:, j, i].max() >= zero_below:
                pairs.append((j, i))
    return tuple(pairs)


def check_pairs(pairs: Sequence[Sequence[int]], n_joints: int,
                n_planes: int) -> tuple[tuple[int, int], ...]:
    """Validate explicit (joint, plane) index pairs."""
    out = []
    for pair in pairs:
        if len(pair) != 2:
            raise PlanningConfigError(f'controllability pair {pair!r}: expected (joint, plane)')
        j, i = int(pair[0]), int(pair[1])
        if not (0 <= j < n_joints and 0 <= i < n_planes):
            raise PlanningConfigError(
                f'controllability pair {(j, i)}: joint index in [0, {n_joints - 1}], plane '
                f'index in [0, {n_planes - 1}]')
        out.append((j, i))
    return tuple(out)


def geometric_functions(chain: Chain, pairs: Sequence[tuple[int, int]],
                        eps: float) -> tuple[ca.Function, ca.Function]:
    """(c_C, F) as CasADi Functions of q.

    c_C(q) = Σ_(j,i)∈pairs (1 − sqrt((z_jᵀ n_i)² + ε))   (eqs. 12, 20, smooth)
    F(q)[j, i] = |z_jᵀ n_i| for j upstream of plane i, else 0   (eq. 11, exact)
    """
    n = len(chain.actuated)
    if n == 0:
        raise PlanningConfigError('kinematic chain has no actuated joints')
    q = ca.SX.sym('q', n)
    axes = symbolic_world_axes(chain, q)
    names = [j.name for j in chain.joints]
    act, planes = chain.actuated, chain.planes
    F = ca.SX.zeros(n, len(planes))
    dots = {}
    for i, p in enumerate(planes):
        for jj, a in enumerate(act):
            if names.index(a) < names.index(p):
                dots[(jj, i)] = ca.dot(axes[a], axes[p])
                F[jj, i] = ca.fabs(dots[(jj, i)])
    cost = ca.SX(0)
    for jj, i in pairs:
        s = dots.get((jj, i), ca.SX(0))
        cost = cost + 1 - ca.sqrt(s * s + eps)
    return (ca.Function('c_C', [q], [cost], ['q'], ['c_C']),
            ca.Function('F', [q], [F], ['q'], ['F']))


def tip_function(chain: Chain | None) -> ca.Function | None:
    """World position of the chain's tip (undeformed) as a CasADi Function of q, for the
    clearance constraints (5d)."""
    if chain is None:
        return None
    n = len(chain.actuated)
    q = ca.SX.sym('q', n)
    R = ca.SX.eye(3)
    p = ca.SX.zeros(3)
    k = 0
    for joint in chain.joints:
        p = p + R @ ca.DM(np.asarray(joint.xyz, dtype=float))
        R = R @ _rpy_matrix_sx(joint.rpy)
        if joint.kind == 'actuated':
            R = R @ _axis_angle_sx(joint.axis, q[k])
            k += 1
    p = p + R @ ca.DM(np.asarray(chain.tip_xyz, dtype=float))
    return ca.Function('tip', [q], [p], ['q'], ['p'])


def tie_break_direction(chain: Chain, pairs: Sequence[tuple[int, int]],
                        reference_q: Sequence[float] | None = None) -> ca.Function:
    """Function q → unit direction of steepest increase of Σ σ_ji z_jᵀn_i(q), where
    σ_ji = sign(z_jᵀn_i) at `reference_q` (default 0, where damping gains are tuned).

    |·| in eq. (9) makes configurations mirror-symmetric (e.g. q2 = −π/2 ± d for TUDORA), and
    −π/2 itself is a saddle of c_C. A cold-start guess nudged along this direction makes the
    planner leave such a saddle towards the side where the coupling keeps the sign the
    fixed-gain vibration damping (eq. 1) was tuned with.
    """
    n = len(chain.actuated)
    q = ca.SX.sym('q', n)
    axes = symbolic_world_axes(chain, q)
    act, planes = chain.actuated, chain.planes
    dots = [ca.dot(axes[act[j]], axes[planes[i]]) for j, i in pairs]
    ref = np.zeros(n) if reference_q is None else np.asarray(reference_q, float)
    f_ref = ca.Function('d', [q], [ca.vertcat(*dots)] if dots else [ca.SX.zeros(1)])
    signs = np.sign(np.array(f_ref(ca.DM(ref))).ravel()) if dots else np.zeros(1)
    total = sum(float(sg if sg != 0 else 1.0) * d for sg, d in zip(signs, dots)) if dots \
        else ca.SX(0)
    grad = ca.gradient(total, q)
    unit = grad / ca.sqrt(ca.sumsqr(grad) + 1e-12)
    return ca.Function('tie_break', [q], [unit], ['q'], ['direction'])
