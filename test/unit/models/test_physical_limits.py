"""physical_limits: torque–speed line, hard stops, validation (closed forms)."""
import math

import numpy as np
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.physical_limits import (
    PhysicalLimits,
    motor_torque,
    motor_torque_scalar,
    stiffness_for_contact_frequency,
    stop_contact_frequency,
    stop_energy,
    stop_torque,
    stop_torque_scalar,
)


def lim1(**kw):
    base = dict(position_min=-1.0, position_max=2.0, stop_stiffness=100.0, stop_damping=3.0,
                no_load_speed=10.0, torque_limit=4.0)
    base.update(kw)
    return PhysicalLimits.build(1, **base)


def test_build_broadcasts_scalars_and_defaults_to_no_limit():
    lim = PhysicalLimits.build(3, torque_limit=[1.0, 2.0, 3.0])
    assert lim.torque_limit.tolist() == [1.0, 2.0, 3.0]
    assert np.all(lim.position_min == -math.inf) and np.all(lim.position_max == math.inf)
    assert np.all(lim.no_load_speed == math.inf)
    assert not lim.has_stops and not lim.has_speed_limit
    assert lim.n_joints == 3
    with pytest.raises(ValueError):
        lim.torque_limit[0] = 5.0     # read-only arrays


def test_no_limits_pass_the_command_through():
    lim = PhysicalLimits.none(2)
    tau = np.array([1e6, -3.0])
    assert motor_torque(tau, [1e3, -1e3], lim).tolist() == tau.tolist()
    assert stop_torque([1e3, -1e3], [5.0, -5.0], lim).tolist() == [0.0, 0.0]


@pytest.mark.parametrize('omega', [0.0, 2.5, 5.0, 7.5, 9.99])
def test_driving_torque_follows_the_torque_speed_line(omega):
    lim = lim1()
    # full positive command while moving forwards: τ = τ_max (1 − ω/ω0)
    assert motor_torque([100.0], [omega], lim)[0] == pytest.approx(4.0 * (1 - omega / 10.0))
    # symmetric in reverse
    assert motor_torque([-100.0], [-omega], lim)[0] == pytest.approx(-4.0 * (1 - omega / 10.))


def test_small_command_below_the_line_is_unchanged():
    lim = lim1()
    assert motor_torque([1.0], [5.0], lim)[0] == 1.0    # bound 2 N·m
    assert motor_torque([3.0], [5.0], lim)[0] == pytest.approx(2.0)


@pytest.mark.parametrize('omega', [10.0, 15.0, 1e9])
def test_no_driving_torque_at_and_beyond_no_load_speed(omega):
    lim = lim1()
    assert motor_torque([4.0], [omega], lim)[0] == 0.0
    assert motor_torque([-4.0], [-omega], lim)[0] == 0.0


@pytest.mark.parametrize('omega', [0.0, 5.0, 10.0, 50.0])
def test_braking_torque_keeps_the_full_limit(omega):
    lim = lim1()
    assert motor_torque([-100.0], [omega], lim)[0] == -4.0
    assert motor_torque([100.0], [-omega], lim)[0] == 4.0
    assert motor_torque([-1.5], [omega], lim)[0] == -1.5


def test_torque_is_clipped_at_the_limit_at_rest():
    lim = lim1()
    assert motor_torque([7.0, -7.0], [0.0, 0.0], PhysicalLimits.build(2, torque_limit=4.0)
                        ).tolist() == [4.0, -4.0]
    assert motor_torque([7.0], [0.0], lim)[0] == 4.0


def test_inf_torque_limit_with_speed_limit_gives_no_nan():
    lim = PhysicalLimits.build(1, no_load_speed=2.0)
    with np.errstate(all='raise'):
        assert motor_torque([3.0], [2.0], lim)[0] == 0.0
        assert motor_torque([3.0], [1.0], lim)[0] == 3.0


def test_zero_inside_the_range():
    lim = lim1()
    for q in (-1.0, 0.0, 1.5, 2.0):
        assert stop_torque([q], [7.0], lim)[0] == 0.0
    assert stop_energy([0.5], lim) == 0.0


def test_stop_is_a_spring_damper_closed_form():
    lim = lim1()
    # entering the upper stop: −k p − d v
    assert stop_torque([2.1], [0.5], lim)[0] == pytest.approx(-100 * 0.1 - 3 * 0.5)
    # entering the lower stop, symmetric
    assert stop_torque([-1.1], [-0.5], lim)[0] == pytest.approx(+100 * 0.1 + 3 * 0.5)
    assert stop_energy([2.1], lim) == pytest.approx(0.5 * 100 * 0.01)


def test_stop_is_symmetric():
    lim = PhysicalLimits.build(1, position_min=-0.5, position_max=0.5, stop_stiffness=80.0,
                               stop_damping=2.0)
    for p, v in [(0.01, 0.3), (0.05, -0.1), (0.2, 0.0)]:
        assert stop_torque([0.5 + p], [v], lim)[0] == -stop_torque([-0.5 - p], [-v], lim)[0]


@pytest.mark.parametrize('v', [-0.01, -1.0, -100.0])
def test_damping_never_attracts_into_the_upper_stop(v):
    lim = lim1()
    tau = stop_torque([2.01], [v], lim)[0]       # leaving the stop quickly
    assert tau <= 0.0
    assert tau == pytest.approx(min(0.0, -100 * 0.01 - 3 * v))


@pytest.mark.parametrize('v', [0.01, 1.0, 100.0])
def test_damping_never_attracts_into_the_lower_stop(v):
    lim = lim1()
    tau = stop_torque([-1.01], [v], lim)[0]
    assert tau >= 0.0
    assert tau == pytest.approx(max(0.0, 100 * 0.01 - 3 * v))


def test_contact_frequency_round_trip():
    k = stiffness_for_contact_frequency(50.0, 0.02)
    assert k == pytest.approx(0.02 * (2 * math.pi * 50) ** 2)
    assert stop_contact_frequency(k, 0.02) == pytest.approx(50.0)


@pytest.mark.parametrize('kw,match', [
    (dict(torque_limit=[1.0, 2.0]), r'torque_limit = \[1.0, 2.0\]: expected a number or 3'),
    (dict(torque_limit=0.0), r'torque_limit\[0\] = 0: expected a value > 0'),
    (dict(no_load_speed=[1.0, -1.0, 1.0]), r'no_load_speed\[1\] = -1: expected a value > 0'),
    (dict(position_min=1.0, position_max=1.0, stop_stiffness=1.0),
     r'position_min\[0\] = 1 >= position_max\[0\] = 1'),
    (dict(position_max=1.0), r'stop_stiffness\[0\] = 0: joint 0 has a position stop'),
    (dict(stop_stiffness=math.inf), r'stop_stiffness\[0\] = inf: expected a finite'),
    (dict(stop_damping=-1.0), r'stop_damping\[0\] = -1: expected a finite value >= 0'),
    (dict(torque_limit=[1.0, math.nan, 1.0]), r'torque_limit\[1\] = nan'),
    (dict(position_min=math.inf), r'position_min\[0\] = inf'),
    (dict(torque_limt=1.0), r"unknown field 'torque_limt'"),
    (dict(torque_limit='abc'), r"torque_limit = 'abc': expected a number"),
])
def test_validation_errors_are_one_line_and_name_the_field(kw, match):
    with pytest.raises(ConfigError, match=match) as err:
        PhysicalLimits.build(3, **kw)
    assert '\n' not in str(err.value)


@pytest.mark.parametrize('n', [0, -1, 1.5, True, 'two'])
def test_bad_joint_count(n):
    with pytest.raises(ConfigError, match='expected an integer >= 1'):
        PhysicalLimits.build(n)


def test_scalar_versions_agree_with_the_array_functions():
    lim = lim1()
    rng = np.random.default_rng(3)
    for tau, w, q, v in rng.uniform([-10, -15, -1.5, -5], [10, 15, 2.5, 5], size=(500, 4)):
        assert motor_torque_scalar(tau, w, 4.0, 10.0) == pytest.approx(
            motor_torque([tau], [w], lim)[0], abs=1e-12)
        assert stop_torque_scalar(q, v, -1.0, 2.0, 100.0, 3.0) == pytest.approx(
            stop_torque([q], [v], lim)[0], abs=1e-12)
