"""Visual (and collision) shapes of a finite-segment arm's URDF links, from the robot file.

Per pinocchio body (named as in :class:`~flexarm_nodes.models.finite_segment.ArmModel`):

- an elastic link's beam pieces: boxes along the link's x axis, the piece length (Δ/2 for
  the root piece on the link body and the last segment, Δ between), thickness 2c along the
  deflection direction d = b × x (b = bending axis) and width A / 2c along b (the
  rectangle's own width; a custom section gets the box of the same area and thickness);
- a rigid link with an end offset: a cylinder from its origin to the next joint, radius from
  its inertia about that axis (solid cylinder, I = m r² / 2);
- a lumped body (an elastic link's root body, a link's tip mass): a sphere at its centre of
  mass with the radius of the solid sphere of that mass and mean inertia (I = 2 m r² / 5).

Radii are clipped to [MIN_RADIUS, MAX_RADIUS]; massless bodies get no sphere.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from flexarm_nodes.models.finite_segment_spec import ArmSpec, ElasticSpec, Inertial

MIN_RADIUS = 0.005   # [m]
MAX_RADIUS = 0.1     # [m]
ROD_RADIUS = 0.01    # [m] a massless rigid link's cylinder


@dataclass(frozen=True)
class Shape:
    """A URDF geometry in its link frame: kind 'box' (size x, y, z [m]), 'cylinder' (radius,
    length [m], along the origin's z) or 'sphere' (radius [m]); origin xyz [m], rpy [rad]."""

    kind: str
    size: tuple[float, ...]
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)


def _t(v) -> tuple[float, float, float]:
    a, b, c = (float(x) for x in v)
    return (a, b, c)


def _clip(r: float) -> float:
    return float(np.clip(r, MIN_RADIUS, MAX_RADIUS))


def _sphere(body: Inertial, at=(0.0, 0.0, 0.0)) -> list[Shape]:
    if body.mass <= 0:
        return []
    i_mean = float(np.trace(np.asarray(body.inertia, dtype=float))) / 3.0
    r = np.sqrt(2.5 * i_mean / body.mass) if i_mean > 0 else MIN_RADIUS
    return [Shape('sphere', (_clip(r),), _t(np.asarray(at) + np.asarray(body.com)))]


def _beam(e: ElasticSpec, length: float) -> Shape:
    """Box of a beam piece [0, length] along x."""
    b = np.asarray(e.bending_axis, dtype=float)
    d = np.cross(b, [1.0, 0.0, 0.0])
    thick = 2.0 * e.half_thickness
    roll = float(np.arctan2(d[2], d[1]))        # box y onto d, box z onto b
    return Shape('box', (length, thick, e.area / thick), (length / 2.0, 0.0, 0.0),
                 (roll, 0.0, 0.0))


def _rod(start, end, radius: float) -> list[Shape]:
    """Cylinder from start to end (link frame) [m]."""
    start, end = np.asarray(start, dtype=float), np.asarray(end, dtype=float)
    v = end - start
    n = float(np.linalg.norm(v))
    if n <= 1e-12:
        return []
    R = pin.Quaternion.FromTwoVectors(np.array([0.0, 0.0, 1.0]), v / n).matrix()
    return [Shape('cylinder', (radius, n), _t((start + end) / 2.0),
                  _t(pin.rpy.matrixToRpy(R)))]


def _rod_radius(body: Inertial, axis: np.ndarray) -> float:
    if body.mass <= 0:
        return ROD_RADIUS
    a = axis / np.linalg.norm(axis)
    i_axis = float(a @ np.asarray(body.inertia, dtype=float) @ a)
    return _clip(np.sqrt(2.0 * i_axis / body.mass)) if i_axis > 0 else ROD_RADIUS


def link_shapes(spec: ArmSpec) -> dict[str, list[Shape]]:
    """Body name → its shapes (module docstring), every body of build_model(spec)."""
    out: dict[str, list[Shape]] = {}
    for js in spec.joints:
        lk = js.link
        end = np.asarray(lk.end_xyz, dtype=float)
        if lk.elastic is None:
            shapes = _rod((0.0, 0.0, 0.0), end, _rod_radius(lk.body, end)) \
                if np.linalg.norm(end) > 0 else _sphere(lk.body)
            out[lk.name] = shapes + _sphere(lk.tip)
            continue
        e = lk.elastic
        dx = e.spacing
        out[lk.name] = [_beam(e, dx / 2.0)] + _sphere(lk.body)
        for k in range(e.segments):
            last = k == e.segments - 1
            shapes = [_beam(e, dx / 2.0 if last else dx)]
            if last:
                tip = (dx / 2.0, 0.0, 0.0)
                shapes += _sphere(lk.tip, tip)
                shapes += _rod(tip, np.asarray(tip) + end, e.half_thickness)
            out[f'{lk.name}_seg{k + 1}'] = shapes
    return out
