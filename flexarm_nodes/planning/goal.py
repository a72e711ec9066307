"""Goal validation shared by the planner node and ``flexarm goal`` ([EAMPC] §3.3: x_f ∈ X).

Every rejection is a :class:`~flexarm_nodes.planning.errors.GoalRejected` with one line
naming the bad value and the accepted range; nothing moves on a rejected goal.
"""
from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from flexarm_nodes.planning.errors import GoalRejected
from flexarm_nodes.planning.settings import MpcSettings


def check_configuration(values, n: int, what: str = 'goal') -> np.ndarray:
    """Length n and finite, else GoalRejected."""
    try:
        arr = np.asarray(values, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise GoalRejected(f'{what}: not a list of numbers: {values!r}') from None
    if arr.size != n:
        raise GoalRejected(f'{what}: expected {n} joint positions, got {arr.size}')
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise GoalRejected(f'{what}[{bad[0]}] = {arr[bad[0]]}: must be a finite angle [rad]')
    return arr


def order_goal(names: Sequence[str], positions: Sequence[float],
               joint_names: Sequence[str]) -> np.ndarray:
    """Positions given under `names` (empty = joint order) in `joint_names` order."""
    joint_names = tuple(joint_names)
    if not names:
        return check_configuration(positions, len(joint_names))
    if len(names) != len(positions):
        raise GoalRejected(f'goal: {len(names)} names but {len(positions)} positions')
    out = {}
    for name, value in zip(names, positions):
        if name not in joint_names:
            raise GoalRejected(
                f'goal: unknown joint {name!r}; expected {", ".join(joint_names)}')
        if name in out:
            raise GoalRejected(f'goal: joint {name!r} given twice')
        out[name] = value
    missing = [j for j in joint_names if j not in out]
    if missing:
        raise GoalRejected(f'goal: missing joint(s) {", ".join(missing)}')
    return check_configuration([out[j] for j in joint_names], len(joint_names))


def validate_goal(values, settings: MpcSettings,
                  joint_names: Sequence[str] | None = None) -> np.ndarray:
    """A goal inside the box x_min ≤ x_f ≤ x_max of eq. (3), else GoalRejected."""
    x = check_configuration(values, settings.n)
    lo, hi = np.asarray(settings.x_min), np.asarray(settings.x_max)
    for i in range(settings.n):
        if not lo[i] <= x[i] <= hi[i]:
            name = joint_names[i] if joint_names else f'joint {i + 1}'
            raise GoalRejected(
                f'goal: {name} = {x[i]:.4g} rad outside its limits [{lo[i]:g}, {hi[i]:g}] rad')
    return x
