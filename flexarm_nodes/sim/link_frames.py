"""The arm's frame tree for /tf and /tf_static, and its composition (ROS-free).

plant_sim publishes the plant's link frames (``Plant.link_frames()``: every link of
robot_description, the elastic segments included, in its parent link, at the current state)
on /tf and the fixed ones on /tf_static: ``world → base_link`` (identity: the plant's world
frame is its base frame, where arm_markers are drawn) and ``Plant.fixed_frames()`` (tip and
sensor frames). Every frame but the world frame gets the node's ``frame_prefix`` (as
robot_state_publisher's ``frame_prefix``: a second arm in another namespace keeps its own
frame names).

:class:`FrameTree` composes a received set of transforms root → leaf as a tf listener does
(tests, the docs figure); :class:`SimTimeRate` decides at which sample stamps /tf is due.
"""
from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from flexarm_msgs_py.values import FrameTransform
from flexarm_nodes.models.kinematics import quaternion_matrix
from flexarm_nodes.models.plant import Plant
from flexarm_nodes.sim.errors import SimError

BASE_LINK = 'base_link'
IDENTITY = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))


class FrameError(SimError, LookupError):
    """A frame is not connected to the requested root."""


def _prefixed(f: FrameTransform, prefix: str, world: str = '') -> FrameTransform:
    if not prefix:
        return f
    parent = f.parent if f.parent == world else prefix + f.parent
    return FrameTransform(parent, prefix + f.child, f.translation, f.rotation)


def static_frames(plant: Plant, world_frame: str, prefix: str = '') -> list[FrameTransform]:
    """/tf_static: world → base_link (identity) and the plant's fixed frames, prefixed."""
    world = FrameTransform(world_frame, BASE_LINK, *IDENTITY)
    return [_prefixed(f, prefix, world_frame) for f in [world, *plant.fixed_frames()]]


def moving_frames(plant: Plant, prefix: str = '') -> list[FrameTransform]:
    """/tf: the plant's link frames at its current state, prefixed."""
    return [_prefixed(f, prefix) for f in plant.link_frames()]


class FrameTree:
    """The latest transform per child frame; poses composed along the parent links."""

    def __init__(self, transforms: Iterable[FrameTransform] = ()) -> None:
        self.by_child: dict[str, FrameTransform] = {}
        self.update(transforms)

    def update(self, transforms: Iterable[FrameTransform]) -> None:
        for f in transforms:
            self.by_child[f.child] = f

    def pose(self, frame: str, root: str) -> tuple[np.ndarray, np.ndarray]:
        """(R, p) of `frame` in `root`: p_root = R p_frame + p. Raises FrameError naming the
        frame where the chain breaks."""
        R, p = np.eye(3), np.zeros(3)
        cur, seen = frame, set()
        while cur != root:
            f = self.by_child.get(cur)
            if f is None or cur in seen:
                raise FrameError(f'frame {cur!r} has no parent toward {root!r} (known: '
                                 f'{", ".join(sorted(self.by_child))})')
            seen.add(cur)
            Rf = quaternion_matrix(f.rotation)
            R, p = Rf @ R, Rf @ p + np.asarray(f.translation, dtype=float)
            cur = f.parent
        return R, p


class SimTimeRate:
    """True at the first sample, then at the first sample at or after each further multiple
    of the period 1/rate in sim time (rate 0: never): the average rate is `rate`, and each
    gap is within one sample period of 1/rate."""

    def __init__(self, rate_hz: float) -> None:
        self.period_ns = int(round(1e9 / rate_hz)) if rate_hz > 0 else 0
        self.next_ns: int | None = None

    def due(self, stamp_ns: int) -> bool:
        if self.period_ns == 0:
            return False
        if self.next_ns is not None and stamp_ns < self.next_ns:
            return False
        base = stamp_ns if self.next_ns is None else self.next_ns
        k = (stamp_ns - base) // self.period_ns + 1
        self.next_ns = base + k * self.period_ns
        return True
