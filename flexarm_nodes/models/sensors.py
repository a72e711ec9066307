"""Sensor imperfections: gain, offset, noise, quantisation, saturation (seeded, reproducible).

measured = clip(quantise(gain · true + offset + noise), ±saturation)
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class ChannelSpec:
    """One scalar sensor channel.

    gain: scale from the physical quantity to the reported one [-].
    offset: additive offset in reported units.
    noise_std: standard deviation of white Gaussian noise in reported units.
    quantization: resolution in reported units (0: continuous).
    saturation: |reported| is clipped here (inf: none).
    """

    name: str
    gain: float = 1.0
    offset: float = 0.0
    noise_std: float = 0.0
    quantization: float = 0.0
    saturation: float = float('inf')


class SensorBank:
    """A vector of channels measured together with one random generator."""

    def __init__(self, channels: Sequence[ChannelSpec], rng: np.random.Generator) -> None:
        self.channels = tuple(channels)
        self.names = tuple(c.name for c in self.channels)
        self._gain = np.array([c.gain for c in self.channels], dtype=float)
        self._offset = np.array([c.offset for c in self.channels], dtype=float)
        self._noise = np.array([c.noise_std for c in self.channels], dtype=float)
        self._quant = np.array([c.quantization for c in self.channels], dtype=float)
        self._sat = np.array([c.saturation for c in self.channels], dtype=float)
        self._rng = rng

    def measure(self, true: np.ndarray) -> np.ndarray:
        """Reported values for the true physical values."""
        y = self._gain * np.asarray(true, dtype=float) + self._offset
        if np.any(self._noise > 0):
            y = y + self._noise * self._rng.standard_normal(y.shape)
        q = self._quant
        if np.any(q > 0):
            y = np.where(q > 0, np.round(y / np.where(q > 0, q, 1.0)) * q, y)
        return np.clip(y, -self._sat, self._sat)
