"""HeldCommand: zero-order hold, rejected vectors never replace the held value."""
import math

import numpy as np

from flexarm_nodes.sim.commands import HeldCommand


def test_nan_inf_and_wrong_length_are_dropped_and_counted():
    h = HeldCommand(('a', 'b'), 'motor_effort.effort')
    assert h.offer([], [1.0, 2.0], now=0.0)
    assert not h.offer([], [math.nan, 2.0], now=0.1)
    assert 'not finite' in h.last_error
    assert not h.offer([], [1.0, math.inf], now=0.1)
    assert not h.offer([], [1.0], now=0.1)
    assert 'expected 2 values, got 1' in h.last_error
    assert not h.offer(['a', 'zz'], [1.0, 2.0], now=0.1)
    assert h.dropped == 4 and h.accepted == 1
    np.testing.assert_array_equal(h.values, [1.0, 2.0])
    assert h.received_at == 0.0


def test_named_values_are_reordered():
    h = HeldCommand(('a', 'b'), 'x')
    assert h.offer(['b', 'a'], [2.0, 1.0], now=0.0)
    np.testing.assert_array_equal(h.values, [1.0, 2.0])


def test_stale_after_timeout_and_before_first_command():
    h = HeldCommand(('a',), 'x')
    assert h.is_stale(0.0, 0.1)  # nothing received yet
    assert not h.is_stale(0.0, 0.0)  # watchdog off
    h.offer([], [1.0], now=1.0)
    assert not h.is_stale(1.1, 0.1 + 1e-9)
    assert h.is_stale(1.2, 0.1)
    assert not h.is_stale(100.0, 0.0)
