"""From recorded joint samples to identification data (ROS-free): resampling, zero-phase
filtering, differentiation and parallel filtering of the regressor.

1. `prepare`: resample θ, θ̇, τ onto a uniform grid at the median sample rate (linear
   interpolation); low-pass θ and θ̇ with a zero-phase Butterworth filter (forward and
   backward, scipy.signal.sosfiltfilt) at `state_cutoff_hz`, well above the excitation's
   harmonics; θ̈ = central difference of the filtered θ̇ (numpy.gradient), filtered once
   more; then keep every k-th sample to `regressor_rate_hz`.
2. `parallel_filter`: the regressor W(θ, θ̇, θ̈) is built from these samples and every
   one of its columns, and the torque, is low-passed by the same zero-phase filter at
   `cutoff_hz`, cut by `edge` seconds at both ends and decimated to `rate_hz`. Because the
   filter is linear, filter(τ) = filter(W) δ holds exactly for the rigid model, friction
   steps included; filtering θ̇ first and taking the friction's sign of the filtered speed
   would not commute with the filter (the step is smeared differently in τ and in W).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.signal

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.parameters import check_ranges, param


@dataclass(frozen=True)
class FilterSettings:
    """Filtering and decimation (module docstring)."""

    state_cutoff_hz: float = field(default=20.0, metadata=param(
        'zero-phase low-pass of θ, θ̇ before differentiation', 'Hz', low=0.1, high=1e3))
    regressor_rate_hz: float = field(default=250.0, metadata=param(
        'rate at which the regressor is built', 'Hz', low=1.0, high=1e4))
    cutoff_hz: float = field(default=4.0, metadata=param(
        'zero-phase low-pass of the regressor columns and the torque', 'Hz', low=0.1,
        high=1e3))
    order: int = field(default=4, metadata=param(
        'Butterworth order (doubled by the forward-backward run)', '', low=1, high=10))
    rate_hz: float = field(default=100.0, metadata=param(
        'rate of the identification samples after decimation', 'Hz', low=1.0, high=1e4))
    edge: float = field(default=0.5, metadata=param(
        'time cut at each end (filter transients)', 's', low=0.0, high=60.0))

    def __post_init__(self) -> None:
        check_ranges(self, IdentificationError)   # the ranges declared above
        if self.cutoff_hz >= 0.5 * self.regressor_rate_hz:
            raise IdentificationError(f'cutoff_hz = {self.cutoff_hz:g}: expected below half '
                                      f'the regressor rate, {0.5 * self.regressor_rate_hz:g} Hz')


@dataclass(frozen=True)
class JointSamples:
    """Uniform samples at rate `fs` [Hz]: t (N,) [s]; q, qd, qdd, tau (N, n)."""

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    tau: np.ndarray
    fs: float


def _lowpass(x: np.ndarray, cutoff: float, fs: float, order: int) -> np.ndarray:
    sos = scipy.signal.butter(order, cutoff, fs=fs, output='sos')
    return scipy.signal.sosfiltfilt(sos, x, axis=0)


def prepare(t, q, qd, tau, settings: FilterSettings = FilterSettings()) -> JointSamples:
    """Step 1 of the module docstring. IdentificationError for too few samples,
    non-increasing times, mismatched shapes or a cutoff at or above the Nyquist rate."""
    t = np.asarray(t, dtype=float)
    q, qd, tau = (np.asarray(x, dtype=float) for x in (q, qd, tau))
    if t.ndim != 1 or t.size < 50:
        raise IdentificationError(f'{t.size} samples: expected at least 50')
    if q.ndim != 2 or not q.shape == qd.shape == tau.shape or q.shape[0] != t.size:
        raise IdentificationError(f'samples: shapes {q.shape}, {qd.shape}, {tau.shape} for '
                                  f'{t.size} times')
    if not (np.all(np.isfinite(q)) and np.all(np.isfinite(qd)) and np.all(np.isfinite(tau))):
        raise IdentificationError('samples: non-finite positions, velocities or torques')
    if not np.all(np.diff(t) > 0):
        raise IdentificationError('sample times: expected strictly increasing times')
    dt = float(np.median(np.diff(t)))
    fs = 1.0 / dt
    s = settings
    if s.state_cutoff_hz >= 0.5 * fs or s.regressor_rate_hz > fs * 1.001:
        raise IdentificationError(f'state_cutoff_hz = {s.state_cutoff_hz:g}, '
                                  f'regressor_rate_hz = {s.regressor_rate_hz:g}: expected '
                                  f'below the samples\' Nyquist rate {0.5 * fs:g} Hz and '
                                  f'their rate {fs:g} Hz')
    tu = np.arange(t[0], t[-1], dt)

    def resample(x):
        return np.column_stack([np.interp(tu, t, x[:, j]) for j in range(x.shape[1])])

    qf = _lowpass(resample(q), s.state_cutoff_hz, fs, s.order)
    qdf = _lowpass(resample(qd), s.state_cutoff_hz, fs, s.order)
    qddf = _lowpass(np.gradient(qdf, dt, axis=0), s.state_cutoff_hz, fs, s.order)
    step = max(1, int(round(fs / s.regressor_rate_hz)))
    idx = np.arange(0, tu.size, step)
    return JointSamples(tu[idx], qf[idx], qdf[idx], qddf[idx], resample(tau)[idx],
                        fs / step)


def parallel_filter(W: np.ndarray, samples: JointSamples,
                    settings: FilterSettings = FilterSettings()
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Step 2 of the module docstring: (filtered W with rows sample by sample, filtered
    torques (M, n)) for a regressor W stacked over `samples` (N n rows)."""
    N, n = samples.tau.shape
    if W.shape[0] != N * n:
        raise IdentificationError(f'regressor: {W.shape[0]} rows for {N} samples of {n} '
                                  'joints')
    s, fs = settings, samples.fs
    if s.cutoff_hz >= 0.5 * fs:
        raise IdentificationError(f'cutoff_hz = {s.cutoff_hz:g}: expected below the Nyquist '
                                  f'rate {0.5 * fs:g} Hz of the regressor samples')
    keep = (samples.t >= samples.t[0] + s.edge) & (samples.t <= samples.t[-1] - s.edge)
    idx = np.flatnonzero(keep)[::max(1, int(round(fs / s.rate_hz)))]
    if idx.size < 10:
        raise IdentificationError(f'{samples.t[-1] - samples.t[0]:.3g} s of samples: too '
                                  f'short after cutting {s.edge:g} s at each end')
    Wf = _lowpass(W.reshape(N, n, -1), s.cutoff_hz, fs, s.order)[idx]
    tf = _lowpass(samples.tau, s.cutoff_hz, fs, s.order)[idx]
    return Wf.reshape(idx.size * n, -1), tf
