"""signals.py: differentiation of a closed-form motion and parallel filtering."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.signals import (
    FilterSettings,
    JointSamples,
    parallel_filter,
    prepare,
)


def test_a_sine_is_differentiated_with_zero_phase():
    t = np.arange(0.0, 10.0, 1e-3)
    w = 2 * np.pi * 0.5
    q = np.column_stack([np.sin(w * t)])
    qd = np.column_stack([w * np.cos(w * t)])
    s = prepare(t, q, qd, q, FilterSettings())
    inner = (s.t > 1.0) & (s.t < 9.0)
    assert s.fs == pytest.approx(250.0)
    assert np.max(np.abs(s.qdd[inner, 0] + w * w * np.sin(w * s.t[inner]))) < 1e-3 * w * w


def test_parallel_filtering_commutes_with_the_linear_model():
    """filter(W) δ = filter(W δ), also across a Coulomb-like jump in a column."""
    rng = np.random.default_rng(0)
    t = np.arange(0.0, 6.0, 4e-3)
    step = np.sign(np.sin(2 * np.pi * 0.7 * t))
    W = np.column_stack([step, rng.normal(size=t.size)])        # one joint: N rows
    delta = np.array([3.0, -0.5])
    tau = (W @ delta)[:, None]
    s = JointSamples(t, tau * 0, tau * 0, tau * 0, tau, 250.0)
    Wf, tf = parallel_filter(W, s, FilterSettings())
    assert tf.shape[0] == Wf.shape[0] > 400
    assert np.max(np.abs(Wf @ delta - tf[:, 0])) < 1e-9


def test_bad_samples_are_refused():
    t = np.arange(100) * 1e-3
    x = np.zeros((100, 2))
    with pytest.raises(IdentificationError, match='at least 50'):
        prepare(t[:10], x[:10], x[:10], x[:10])
    with pytest.raises(IdentificationError, match='strictly increasing'):
        prepare(t[::-1], x, x, x)
    with pytest.raises(IdentificationError, match='non-finite'):
        prepare(t, np.full((100, 2), np.nan), x, x)
    with pytest.raises(IdentificationError, match='Nyquist'):
        prepare(t * 100, x, x, x)
