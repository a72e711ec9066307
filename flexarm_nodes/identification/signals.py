"""From recorded joint samples to identification data: resampling, zero-phase filtering and
differentiation (ROS-free).

1. Resample positions θ, velocities θ̇ and torques τ onto a uniform grid at the median
   sample rate (linear interpolation).
2. Low-pass all three with the same Butterworth filter run forward and backward
   (scipy.signal.sosfiltfilt: zero phase, squared magnitude), cutoff f_c: the excitation's
   harmonics stay, noise and the joints' elastic vibration (ind6: ≥ 8 Hz) go. Filtering τ
   with the same filter keeps τ and the regressor consistent ("parallel filtering").
3. θ̈ is the central difference of the filtered θ̇ (numpy.gradient), filtered once more.
4. Cut `edge` seconds at both ends (filter transients) and decimate to `rate`.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.signal

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.parameters import param


@dataclass(frozen=True)
class FilterSettings:
    """Filtering and decimation (module docstring)."""

    cutoff_hz: float = field(default=4.0, metadata=param(
        'low-pass cutoff of the zero-phase Butterworth filter', 'Hz', low=0.1, high=1e3))
    order: int = field(default=4, metadata=param(
        'Butterworth order (doubled by the forward-backward run)', '', low=1, high=10))
    rate_hz: float = field(default=100.0, metadata=param(
        'rate of the identification samples after decimation', 'Hz', low=1.0, high=1e4))
    edge: float = field(default=0.5, metadata=param(
        'time cut at each end (filter transients)', 's', low=0.0, high=60.0))

    def __post_init__(self) -> None:
        for name, lo, hi, unit in (('cutoff_hz', 0.1, 1e3, ' Hz'), ('rate_hz', 1.0, 1e4, ' Hz'),
                                   ('edge', 0.0, 60.0, ' s')):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not lo <= v <= hi:
                raise IdentificationError(f'{name} = {v!r}: expected a number in '
                                          f'[{lo:g}, {hi:g}]{unit}')
        if isinstance(self.order, bool) or not isinstance(self.order, int) or \
                not 1 <= self.order <= 10:
            raise IdentificationError(f'order = {self.order!r}: expected an integer in [1, 10]')


@dataclass(frozen=True)
class JointSamples:
    """Identification data: t (N,) [s]; q, qd, qdd, tau (N, n)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray


def prepare(t, q, qd, tau, settings: FilterSettings = FilterSettings()) -> JointSamples:
    """JointSamples from raw samples (module docstring). IdentificationError for too few
    samples, non-increasing times, a cutoff at or above the Nyquist rate."""
    t = np.asarray(t, dtype=float)
    q, qd, tau = (np.asarray(x, dtype=float) for x in (q, qd, tau))
    if t.ndim != 1 or t.size < 50:
        raise IdentificationError(f'{t.size} samples: expected at least 50')
    if not q.shape == qd.shape == tau.shape or q.shape[0] != t.size:
        raise IdentificationError(f'samples: shapes {q.shape}, {qd.shape}, {tau.shape} for '
                                  f'{t.size} times')
    if not np.all(np.diff(t) > 0):
        raise IdentificationError('sample times: expected strictly increasing times')
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    if settings.cutoff_hz >= 0.5 * fs:
        raise IdentificationError(f'cutoff_hz = {settings.cutoff_hz:g}: expected below the '
                                  f'Nyquist rate {0.5 * fs:g} Hz of the samples')
    tu = np.arange(t[0], t[-1], dt)

    def resample(x):
        return np.column_stack([np.interp(tu, t, x[:, j]) for j in range(x.shape[1])])

    sos = scipy.signal.butter(settings.order, settings.cutoff_hz, fs=fs, output='sos')

    def lowpass(x):
        return scipy.signal.sosfiltfilt(sos, x, axis=0)

    qf, qdf, tf = lowpass(resample(q)), lowpass(resample(qd)), lowpass(resample(tau))
    qddf = lowpass(np.gradient(qdf, dt, axis=0))
    step = max(1, int(round(fs / settings.rate_hz)))
    keep = (tu >= tu[0] + settings.edge) & (tu <= tu[-1] - settings.edge)
    idx = np.flatnonzero(keep)[::step]
    if idx.size < 10:
        raise IdentificationError(f'{t[-1] - t[0]:.3g} s of samples: too short after cutting '
                                  f'{settings.edge:g} s at each end')
    return JointSamples(tu[idx], qf[idx], qdf[idx], qddf[idx], tf[idx])
