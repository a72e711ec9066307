"""The modes a shaper is designed for: from a plant's linearisation at a pose, or from the
YAML `flexarm identify` writes (schema in docs/bags.md), and one shaper for several modes and
for a move between two poses (docs/offline.md).

Linearisation (joints clamped, q fixed): K_ee φ = ω² M_ee φ with mass-normalised φ; the
modal damping ratio is ζ_k = φ_kᵀ D_ee φ_k / (2 ω_k) (D_ee projected on the mode).

Start and goal poses (pose-dependent frequencies, e.g. tudora3): the modes at each pose come
from the linearisation there, or from an identify document's resting pose nearest to it
(:func:`modes_near`); mode k (ascending frequency) is paired by index.
When the two frequencies differ by at most `merge_spread` (default 5 %) of their mean, one
shaper at the mean frequency (and mean ζ) is used; otherwise the shapers designed at both
frequencies are convolved, so both are cancelled (at twice the added time).
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.offline.errors import ShaperError
from flexarm_nodes.offline.shapers import Shaper, convolve, design


@dataclass(frozen=True)
class Mode:
    """One mode to shape for: f_n [Hz], ζ, where it came from (channel or mode index) and
    the pose [rad] it belongs to."""

    frequency_hz: float
    damping_ratio: float
    label: str = ''
    joint_positions: tuple[float, ...] = ()


def plant_modes(plant, q: Sequence[float], n_modes: int | None = None) -> list[Mode]:
    """The first `n_modes` (default the plant's `n_report`) clamped modes of
    `plant.linearize(q)` with their modal damping ratios (module docstring)."""
    q = np.asarray(q, dtype=float).reshape(-1)
    if q.size != plant.n_joints or not np.all(np.isfinite(q)):
        raise ShaperError(f'pose: expected {plant.n_joints} finite joint positions, got '
                          f'{q.tolist()}')
    lin = plant.linearize(q)
    hz, phi = lin.clamped_modes()
    e = lin.elastic
    n = int(plant.n_report if n_modes is None else n_modes)
    if not 1 <= n <= hz.size:
        raise ShaperError(f'n_modes {n} outside [1, {hz.size}]')
    out = []
    for k in range(n):
        w = 2 * math.pi * float(hz[k])
        zeta = float(phi[:, k] @ lin.D[e, e] @ phi[:, k] / (2 * w))
        out.append(Mode(float(hz[k]), min(max(zeta, 0.0), 0.99), f'mode {k + 1}',
                        tuple(float(v) for v in q)))
    return out


def _number(item: dict, key: str, where: str, low: float, high: float) -> float:
    if key not in item:
        raise ShaperError(f'{where}: missing {key}')
    v = item[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) \
            or not low <= v <= high:
        raise ShaperError(f'{where}: {key} = {v!r} outside [{low:g}, {high:g}]')
    return float(v)


def identified_modes(doc) -> list[Mode]:
    """The modes of a `flexarm identify` document (``identified_modes: {modes: [...]}``;
    each with frequency_hz > 0 and 0 ≤ damping_ratio < 1). Raises ShaperError naming the
    first bad entry."""
    if not isinstance(doc, dict) or not isinstance(doc.get('identified_modes'), dict):
        raise ShaperError('not a flexarm identify document (no identified_modes mapping)')
    modes = doc['identified_modes'].get('modes')
    if not isinstance(modes, list) or not modes:
        raise ShaperError('identified_modes.modes: expected a non-empty list')
    out = []
    for i, item in enumerate(modes):
        where = f'identified_modes.modes[{i}]'
        if not isinstance(item, dict):
            raise ShaperError(f'{where}: expected a mapping')
        f = _number(item, 'frequency_hz', where, 1e-6, 1e6)
        z = _number(item, 'damping_ratio', where, 0.0, 0.99)
        q = item.get('joint_positions', [])
        if not isinstance(q, list) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in q):
            raise ShaperError(f'{where}: joint_positions must be a list of numbers')
        out.append(Mode(f, z, str(item.get('channel', '')), tuple(float(v) for v in q)))
    return out


def distinct_modes(modes: Sequence[Mode], spread: float = 0.05) -> list[Mode]:
    """Modes grouped by frequency (ascending; a mode within `spread` of the group's first
    frequency joins it: the same mode seen by several gauges or poses): one Mode per group
    with the mean frequency and damping ratio, labels joined."""
    out: list[Mode] = []
    group: list[Mode] = []
    for m in sorted(modes, key=lambda m: m.frequency_hz):
        if group and m.frequency_hz > group[0].frequency_hz * (1 + spread):
            out.append(_mean(group))
            group = []
        group.append(m)
    if group:
        out.append(_mean(group))
    return out


def _mean(group: Sequence[Mode]) -> Mode:
    labels = sorted({m.label for m in group if m.label})
    return Mode(float(np.mean([m.frequency_hz for m in group])),
                float(np.mean([m.damping_ratio for m in group])), ', '.join(labels))


def shaper_for_modes(kind: str, modes: Sequence[Mode], vtol: float = 0.05) -> Shaper:
    """`kind` designed at each mode, convolved over the modes (lowest first)."""
    if not modes:
        raise ShaperError('no mode to shape for')
    shapers = [design(kind, m.frequency_hz, m.damping_ratio, vtol) for m in modes]
    out = shapers[0]
    for s in shapers[1:]:
        out = convolve(out, s)
    return out


def pose_pair_modes(start: Sequence[Mode], goal: Sequence[Mode],
                    merge_spread: float = 0.05) -> list[Mode]:
    """The modes to cancel for a move start → goal (module docstring: mean when close,
    both otherwise)."""
    if len(start) != len(goal):
        raise ShaperError(f'start has {len(start)} modes, goal {len(goal)}; pair them by '
                          'index')
    out = []
    for a, b in zip(start, goal):
        mean_f = 0.5 * (a.frequency_hz + b.frequency_hz)
        if abs(a.frequency_hz - b.frequency_hz) <= merge_spread * mean_f:
            out.append(Mode(mean_f, 0.5 * (a.damping_ratio + b.damping_ratio),
                            a.label or b.label))
        else:
            out += [a, b]
    return out


def shaper_for_move(kind: str, plant, q_start: Sequence[float], q_goal: Sequence[float],
                    n_modes: int | None = None, vtol: float = 0.05,
                    merge_spread: float = 0.05) -> Shaper:
    """One shaper for a move of `plant` from q_start to q_goal: the linearised modes at both
    poses (:func:`plant_modes`), paired (:func:`pose_pair_modes`), convolved."""
    modes = pose_pair_modes(plant_modes(plant, q_start, n_modes),
                            plant_modes(plant, q_goal, n_modes), merge_spread)
    return shaper_for_modes(kind, modes, vtol)


def modes_near(modes: Sequence[Mode], q: Sequence[float]) -> list[Mode]:
    """The identified modes of the resting pose nearest to q (Euclidean distance in joint
    space over the poses in `modes`), ascending in frequency. Raises ShaperError when no
    mode has a pose of q's length."""
    q = np.asarray(q, dtype=float).reshape(-1)
    poses = sorted({m.joint_positions for m in modes if len(m.joint_positions) == q.size})
    if not poses or not np.all(np.isfinite(q)):
        raise ShaperError(f'no identified pose with {q.size} joint positions to match '
                          f'{q.tolist()}')
    best = min(poses, key=lambda p: float(np.linalg.norm(np.asarray(p) - q)))
    return sorted((m for m in modes if m.joint_positions == best),
                  key=lambda m: m.frequency_hz)


def shaper_for_identified_move(kind: str, modes: Sequence[Mode], q_start: Sequence[float],
                               q_goal: Sequence[float], vtol: float = 0.05,
                               merge_spread: float = 0.05) -> Shaper:
    """One shaper for a move q_start → q_goal from identified modes (:func:`modes_near` at
    both poses, paired by :func:`pose_pair_modes`, convolved)."""
    pair = pose_pair_modes(modes_near(modes, q_start), modes_near(modes, q_goal),
                           merge_spread)
    return shaper_for_modes(kind, pair, vtol)
