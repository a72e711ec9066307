"""Joint limits, μ rate limiting and the stale-input watchdog."""
import numpy as np
import pytest

from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.limits import JointLimits, VelocityShaper
from flexarm_nodes.control.watchdog import InputWatchdog


def test_reference_is_rate_limited_to_acceleration_limit():
    sh = VelocityShaper(JointLimits.build(1, velocity_max=2.0, acceleration_max=1.0))
    dt = 0.01
    out = [sh.shape([1.0], [0.0], [0.0], dt)[0] for _ in range(150)]
    assert np.max(np.diff(out)) <= 1.0 * dt + 1e-12
    assert out[99] == pytest.approx(1.0)


def test_velocity_clamped_and_position_envelope():
    L = JointLimits.build(1, position_min=-1.0, position_max=1.0, velocity_max=0.5,
                          acceleration_max=2.0)
    sh = VelocityShaper(L)
    sh.reset([0.5])
    assert sh.shape([3.0], [0.0], [0.0], 0.001)[0] == pytest.approx(0.5)
    # 1 mm before the upper limit: v <= sqrt(2 a d)
    v = sh.shape([0.5], [0.0], [0.999], 0.001)[0]
    assert v == pytest.approx(np.sqrt(2 * 2.0 * 0.001))
    assert sh.shape([0.5], [0.1], [1.0], 0.001)[0] == 0.0
    assert sh.shape([-0.5], [0.0], [1.0], 0.001)[0] < 0.0   # moving away is allowed


def test_limits_validated():
    with pytest.raises(ControlConfigError, match='position_min'):
        JointLimits.build(2, position_min=[0, 1], position_max=[1, 0.5])
    with pytest.raises(ControlConfigError, match='expected 3 values'):
        JointLimits.build(3, velocity_max=[1, 2])


def test_watchdog_timeout_and_zero_disables():
    w = InputWatchdog(0.1)
    assert not w.fresh(0.0)
    w.feed(1.0)
    assert w.fresh(1.05)
    assert not w.fresh(1.2)
    assert w.stale_events == 1
    off = InputWatchdog(0.0)
    off.feed(0.0)
    assert off.fresh(1e6)
