"""Time series decoded from a bag: times [s] and named channels (columns)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Series:
    """t: (N,) seconds, increasing; values: (N, m); names: m channel names."""

    t: np.ndarray
    values: np.ndarray
    names: tuple[str, ...]

    def channel(self, name: str) -> np.ndarray:
        return self.values[:, self.names.index(name)]

    def __len__(self) -> int:
        return int(self.t.size)

    @staticmethod
    def from_rows(t: list[float], rows: list[list[float]], names: tuple[str, ...]) -> Series:
        """Build from per-message rows; rows of another width than `names` are dropped."""
        keep = [i for i, r in enumerate(rows) if len(r) == len(names)]
        tt = np.asarray([t[i] for i in keep], dtype=float)
        vals = np.asarray([rows[i] for i in keep], dtype=float).reshape(len(keep), len(names))
        order = np.argsort(tt, kind='stable')
        return Series(tt[order], vals[order], tuple(names))
