"""tudora3's hard stops, motor torque–speed line and integration bounds (finite-segment)."""
from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from flexarm_nodes.errors import ConfigError, PlantDivergedError
from flexarm_nodes.models.finite_segment_plant import FiniteSegmentPlant, NewtonSettings
from flexarm_nodes.models.finite_segment_spec import parse_arm
from flexarm_nodes.models.physical_limits import motor_torque
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.spec import Fields

from .finite_segment_robots import plant_from, tudora3_dict, without_limits

H = 0.0005
HOLD = np.array([0.0, -0.5, 0.8])
#: arm straight up: yaw does not excite the links (cos q2 = 0), so the hub speed is the arm's
UP = np.array([-2.9, -np.pi / 2, 0.0])


def _held(p, tau_joint: int, tau: float, q_hold=HOLD, grav=None) -> np.ndarray:
    """Torque: `tau` on joint `tau_joint`, PD + gravity feed-forward (at q_hold) on the
    other joints."""
    q, v = p.joint_positions(), p.joint_velocities()
    g = p.gravity_torque(q_hold) if grav is None else grav
    out = g + 200.0 * (q_hold - q) - 40.0 * v
    out[tau_joint] = tau
    return out


@pytest.mark.parametrize('joint, start, tau', [(0, 2.5, 60.0), (2, 2.2, 20.0),
                                               (0, -2.5, -60.0)])
def test_full_torque_into_a_stop_comes_to_rest_there(joint, start, tau):
    """Full torque drives the joint into its stop at up to the no-load speed; it stays
    there, pressed in by about τ / k (the links, ζ = 1 %, still ring a little), with a peak
    penetration of a few mrad, and never passes through."""
    p = build_plant('tudora3')
    lim = p.physical_limits
    q0 = HOLD.copy()
    q0[joint] = start
    p.reset(q0)
    grav = p.gravity_torque(q0)
    sign = math.copysign(1.0, tau)
    stop = lim.position_max[joint] if tau > 0 else lim.position_min[joint]
    pen, speed = [], []
    for _ in range(1500):                                  # 3 s
        p.step_n(H, 4, _held(p, joint, tau, q0, grav))
        pen.append(sign * (p.joint_positions()[joint] - stop))
        speed.append(abs(p.joint_velocities()[joint]))
    pen, speed = np.array(pen), np.array(speed)
    last = slice(-250, None)                               # the last 0.5 s
    static = abs(tau) / lim.stop_stiffness[joint]
    print(f'joint {joint}: peak penetration {1e3 * pen.max():.2f} mrad, last 0.5 s '
          f'{1e3 * pen[last].min():.3f}..{1e3 * pen[last].max():.3f} mrad (τ/k = '
          f'{1e3 * static:.3f} mrad), speed <= {speed[last].max():.4f} rad/s')
    assert 0.0 < pen.max() < 0.02
    assert np.all(pen[last] > 0.0)                         # pressed against the stop
    assert pen[last].mean() == pytest.approx(static, rel=0.25)
    assert speed[last].max() < 0.05


def test_full_command_saturates_at_the_no_load_speed():
    """A full command accelerates the joint to the no-load speed and no further; the motor
    torque falls to 0 there (yaw with the arm straight up, so no link rings)."""
    p = build_plant('tudora3')
    w0 = p.physical_limits.no_load_speed[0]
    q0 = UP.copy()
    p.reset(q0)
    speeds = []
    grav = p.gravity_torque(q0)
    for _ in range(750):                                   # 1.5 s, 2.9 rad of travel
        p.step_n(H, 4, _held(p, 0, 1e3, q0, grav))
        speeds.append(p.joint_velocities()[0])
    print(f'joint 1 speed after 1.5 s {speeds[-1]:.5f} rad/s (no-load {w0:g}), peak '
          f'{max(speeds):.5f}, motor torque {p.applied_torque()[0]:.4f} N·m')
    assert speeds[-1] == pytest.approx(w0, rel=2e-3)
    assert max(speeds) < w0 * 1.01
    assert abs(p.applied_torque()[0]) < 0.05 * p.torque_limits[0]


def test_braking_keeps_the_full_torque_above_the_no_load_speed():
    p = build_plant('tudora3')
    grav = p.gravity_torque(HOLD)
    p.reset(HOLD, [3.0, 0.0, 0.0])
    p.step(H, _held(p, 0, -1e3, HOLD, grav))
    assert p.applied_torque()[0] == -p.torque_limits[0]
    p.reset(HOLD, [3.0, 0.0, 0.0])
    p.step(H, _held(p, 0, 1e3, HOLD, grav))
    assert p.applied_torque()[0] == 0.0


def test_plant_motor_law_is_physical_limits_motor_torque():
    """The plant's per-joint (scalar) motor law equals the shared motor_torque."""
    p = build_plant('tudora3')
    terms = p._terms
    rng = np.random.default_rng(0)
    for _ in range(200):
        tau = rng.uniform(-80.0, 80.0, 3) * rng.integers(0, 2, 3)
        w = rng.uniform(-4.0, 4.0, 3) * rng.integers(0, 2, 3)
        tau_c = np.clip(tau, -p.torque_limits, p.torque_limits)
        terms.set_command(tau_c)
        got = [terms.motor(i, float(w[i])) for i in range(3)]
        np.testing.assert_array_equal(got, motor_torque(tau_c, w, p.physical_limits))


def _work_run(p, torque, seconds):
    """Step one internal step at a time; return (max |v|, max passive angle, worst
    E − E0 − W) with W the input work as the trapezoidal step does it: per step
    ½ (τ_start + τ_end) · Δq, τ_start the motor torque the step starts from (the new
    command's at a command change), τ_end the step's applied torque."""
    e0, work, excess, vmax, eta = p.energy(), 0.0, -math.inf, 0.0, 0.0
    lim = p.physical_limits
    for k in range(int(round(seconds / (4 * H)))):
        tau = torque(p, k * 4 * H)
        start = motor_torque(tau, p.joint_velocities(), lim)
        for _ in range(4):
            q0 = p.joint_positions()
            p.step(H, tau)
            end = p.applied_torque()
            work += float(0.5 * (start + end) @ (p.joint_positions() - q0))
            start = end
        vmax = max(vmax, float(np.max(np.abs(p.joint_velocities()))))
        eta = max(eta, float(np.max(np.abs(p.elastic_state()[0]))))
        if k % 25 == 0:
            excess = max(excess, p.energy() - e0 - work)
    return vmax, eta, excess


LIM = np.array([60.0, 60.0, 20.0])


def _bang(f):
    return lambda p, t: LIM * (1.0 if math.sin(2 * math.pi * f * t + 0.3) >= 0 else -1.0)


def _delayed_pi(hold, kp, ki, seed):
    rng = np.random.default_rng(seed)
    st = {'next': 0.0, 'i': np.zeros(3), 'tau': np.zeros(3), 'ref_t': 0.0, 'ref': np.zeros(3)}

    def law(p, t):
        if t >= st['ref_t']:
            st['ref'] = rng.uniform(-12.0, 12.0, 3)
            st['ref_t'] = t + rng.uniform(0.02, 0.5)
        if t + 1e-12 >= st['next']:
            e = st['ref'] - p.joint_velocities()
            st['i'] = np.clip(st['i'] + e * hold, -1.0, 1.0)
            st['tau'] = np.clip(kp * e + ki * st['i'], -LIM, LIM)
            st['next'] = t + hold
        return st['tau']
    return law


@pytest.mark.parametrize('name, q0, dq0, torque', [
    ('bang-bang 0.5 Hz at the torque limits', HOLD, None, _bang(0.5)),
    ('bang-bang 4 Hz (plane 2)', HOLD, None, _bang(4.0)),
    ('bang-bang 125 Hz', HOLD, None, _bang(125.0)),
    ('PI held 40 ms, references ±12 rad/s', [-1.43, -2.57, 1.63], [6.0, -8.0, 10.0],
     _delayed_pi(0.04, 150.0, 300.0, 2)),
])
def test_adversarial_inputs_stay_finite_and_bounded(name, q0, dq0, torque):
    """Inputs that made the single-correction scheme without limits diverge (bench/
    fs_stability.py): with the robot's stops and torque–speed line the arm stays within its
    physical envelope (finite, bounded speeds and deflections) and never gains more energy
    than the motors put in."""
    p = build_plant('tudora3')
    p.reset(q0, dq0)
    vmax, eta, excess = _work_run(p, torque, 4.0)
    print(f'{name}: fastest joint {vmax:.2f} rad/s, largest passive angle {eta:.4f} rad, '
          f'E − E0 − W ≤ {excess:.3g} J')
    assert vmax < 20.0             # gravity falls and link whip on top of the no-load speed
    assert eta < 0.5               # stop impacts at 2 rad/s bend the links hard, but finitely
    assert excess < 0.01


def test_single_correction_scheme_diverges_where_the_shipped_one_does_not():
    """Without stops and speed limit, held full torque spins the arm up; the old scheme (one
    correction, Newton matrix every 16 steps) lets the segment modes grow until the plant
    raises PlantDivergedError; the shipped Newton iteration stays finite at the same
    speeds."""
    spec = parse_arm(Fields(without_limits(tudora3_dict()), '', 'test.yaml'))
    old = FiniteSegmentPlant(spec, newton=NewtonSettings.single_correction())
    new = FiniteSegmentPlant(spec)
    for p in (old, new):
        p.reset(HOLD)
    with pytest.raises(PlantDivergedError, match=r'integration diverged at t = [0-9.]+ s'):
        _work_run(old, _bang(0.5), 1.0)
    vmax, eta, excess = _work_run(new, _bang(0.5), 1.0)
    print(f'shipped scheme: fastest joint {vmax:.1f} rad/s, passive angle {eta:.3f} rad, '
          f'E − E0 − W ≤ {excess:.3g} J; stats {new.newton_stats}')
    assert vmax > 20.0
    assert np.all(np.isfinite(new.joint_positions()))


def test_energy_beyond_the_bound_raises_until_reset():
    p = build_plant('tudora3')
    p.reset(HOLD, [400.0, 0.0, 0.0])
    with pytest.raises(PlantDivergedError) as err:
        p.step(0.002, np.zeros(3))
    msg = str(err.value)
    print(msg)
    assert '\n' not in msg
    assert 'tudora3: integration diverged at t = ' in msg and 'exceeds the bound' in msg
    with pytest.raises(PlantDivergedError):
        p.step(0.002, np.zeros(3))
    p.reset(HOLD)
    p.step(0.002, p.gravity_torque())
    assert np.all(np.isfinite(p.joint_positions()))


@pytest.mark.parametrize('path, value, match', [
    (('stops', 'stiffness'), -1.0, r'joints\[0\]\.stops\.stiffness = -1\.0: must be > 0'),
    (('stops', 'stiffness'), 5.0e6, r'joints\[0\]\.stops\.stiffness = 5e\+06: contact '
                                    r'frequency'),
    (('stops', 'damping'), 1.0e4, r'joints\[0\]\.stops\.damping = 10000: must be <='),
    (('stops', 'position'), [1.0, -1.0], r'joints\[0\]\.stops\.position = \[1\.0, -1\.0\]'),
    (('actuator', 'no_load_speed'), 0.3, r'joints\[0\]\.actuator\.no_load_speed = 0\.3: '
                                         r'must be > the planner velocity limit 0\.5'),
    (('actuator', 'no_load_speed'), 'fast', r'no_load_speed = .fast.: expected a number'),
])
def test_bad_limit_fields_name_the_field(path, value, match):
    d = copy.deepcopy(tudora3_dict())
    d['joints'][0][path[0]][path[1]] = value
    with pytest.raises(ConfigError, match=match) as err:
        plant_from(d)
    assert '\n' not in str(err.value)


def test_stops_default_to_the_position_limits_and_are_optional():
    p = build_plant('tudora3')
    lim = p.physical_limits
    np.testing.assert_allclose(np.c_[lim.position_min, lim.position_max], p.position_limits)
    np.testing.assert_allclose(lim.no_load_speed, p.velocity_limits)
    free = plant_from(without_limits(tudora3_dict())).physical_limits
    assert not free.has_stops and not free.has_speed_limit
    np.testing.assert_allclose(free.torque_limit, p.torque_limits)
