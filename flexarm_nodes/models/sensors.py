"""Sensor imperfections: gain, offset, noise, quantisation, saturation (seeded, reproducible).

measured = clip(quantise(gain · true + offset + noise), ±saturation)
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

NOISE_BLOCK = 256  # noise samples drawn per generator call
SMALL_BANK = 4  # banks up to this many channels are measured on Python floats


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
        # what each call has to do, decided once (measure runs at the sensor rate)
        self._any_noise = bool(np.any(self._noise > 0))
        self._qmask = self._quant > 0
        self._any_quant = bool(np.any(self._qmask))
        self._all_quant = bool(np.all(self._qmask))
        self._qsafe = np.where(self._qmask, self._quant, 1.0)
        self._any_sat = bool(np.any(np.isfinite(self._sat)))
        self._neg_sat = -self._sat
        # noise drawn in blocks: the same stream as one draw per call, less overhead
        self._block = np.zeros((0, len(self.channels)))
        self._block_rows: list[list[float]] = []
        self._params = tuple(zip(self._gain.tolist(), self._offset.tolist(),
                                 self._quant.tolist(), self._sat.tolist()))
        self._row = 0

    def _noise_row(self) -> np.ndarray:
        if self._row >= self._block.shape[0]:
            self._block = self._noise * self._rng.standard_normal((NOISE_BLOCK,
                                                                   len(self.channels)))
            self._block_rows = self._block.tolist()
            self._row = 0
        row = self._row
        self._row += 1
        return row

    def measure(self, true: np.ndarray) -> np.ndarray:
        """Reported values for the true physical values."""
        if len(self.channels) <= SMALL_BANK:
            return self._measure_small(true)
        y = self._gain * np.asarray(true, dtype=float) + self._offset
        if self._any_noise:
            row = self._noise_row()
            y += self._block[row]
        if self._all_quant:
            y /= self._quant
            np.round(y, out=y)
            y *= self._quant
        elif self._any_quant:
            y = np.where(self._qmask, np.round(y / self._qsafe) * self._qsafe, y)
        if self._any_sat:
            np.maximum(y, self._neg_sat, out=y)
            np.minimum(y, self._sat, out=y)
        return y

    def _measure_small(self, true) -> np.ndarray:
        """Same arithmetic on Python floats (a few channels: cheaper than numpy calls).
        round() and np.round both round half to even."""
        x = true.tolist() if isinstance(true, np.ndarray) else [float(v) for v in true]
        noise = None
        if self._any_noise:
            row = self._noise_row()
            noise = self._block_rows[row]
        out = []
        for i, (g, o, q, sat) in enumerate(self._params):
            y = g * x[i] + o
            if noise is not None:
                y += noise[i]
            if q > 0:
                y = round(y / q) * q
            out.append(-sat if y < -sat else sat if y > sat else y)
        return np.array(out)
