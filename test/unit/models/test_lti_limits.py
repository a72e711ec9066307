"""Hub stops and the motor's torque–speed line in the LTI plants (piezo_link: assumed modes,
fem_link: FEM): contact, saturation, torque limits, exactness away from the limits, and the
robot-file fields."""
import copy

import numpy as np
import pytest

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models import assumed_modes_plant, fem_plant
from flexarm_nodes.models.lti_plant import LtiSingleLinkPlant
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.spec import Fields, load_robot_fields

ROBOTS = ('piezo_link', 'fem_link')
DT = 5e-4
#: the hub leaves a stop at no more than this fraction of its impact speed (shipped contact
#: damping ratio ≈ 0.5 on the hub side)
HUB_RESTITUTION = 0.35
#: the arm's angular momentum after every contact is over, as a fraction of the momentum
#: before: the stop damps the hub, but the link's bending energy comes back
ARM_RESTITUTION = 0.85


def shipped(robot):
    fields, _ = load_robot_fields(robot)
    return copy.deepcopy(fields.data)


def build(robot, d) -> LtiSingleLinkPlant:
    mod = assumed_modes_plant if robot == 'piezo_link' else fem_plant
    return mod.build(Fields(d, '', f'{robot}.yaml'), None, 0)


def variant(robot, *, stops=True, speed=True, link_zeta=None, joint_damping=None,
            stop_damping=None):
    d = shipped(robot)
    if not stops:
        d['joint']['stops'] = None
    elif stop_damping is not None:
        d['joint']['stops']['damping'] = stop_damping
    if not speed:
        d['actuator'].pop('no_load_speed')
    if joint_damping is not None:
        d['joint']['damping'] = joint_damping
    if link_zeta is not None:
        if robot == 'piezo_link':
            d['link']['damping_ratio'] = link_zeta
        else:
            d['link']['damping']['zeta'] = [link_zeta, link_zeta]
    return build(robot, d)


def momentum(p: LtiSingleLinkPlant) -> float:
    """Total angular momentum of the arm about the hub axis [N·m·s]."""
    return float((p.M @ p.state()[p.n:])[0])


def limits_of(p):
    lim = p.physical_limits
    return (float(lim.position_max[0]), float(lim.stop_stiffness[0]),
            float(lim.torque_limit[0]), float(lim.no_load_speed[0]))


@pytest.mark.parametrize('robot', ROBOTS)
def test_shipped_robot_files_carry_the_limits(robot):
    p = build_plant(robot)
    lim = p.physical_limits
    assert lim.has_stops and lim.has_speed_limit
    assert p.position_limits.tolist() == [[lim.position_min[0], lim.position_max[0]]]
    assert p.velocity_limits.tolist() == lim.no_load_speed.tolist()
    assert p.torque_limits.tolist() == [p.torque_limit]


@pytest.mark.parametrize('dt', [DT, 0.01])
@pytest.mark.parametrize('robot', ROBOTS)
def test_joint_driven_into_its_stop_stops_there(robot, dt):
    """Full command from 1 rad before the stop: the hub reaches it near the no-load speed,
    penetrates no deeper than the energy bound ½ k p² = ½ J ω_0² + τ_max p and comes to rest
    pressed in by τ_max / k; a 10 ms caller step is resolved at the internal rate."""
    p = build_plant(robot)
    q_max, k, tmax, w0 = limits_of(p)
    bound = (tmax + np.sqrt(tmax ** 2 + k * p.M[0, 0] * w0 ** 2)) / k
    p.reset([q_max - 1.0])
    q = []
    for _ in range(int(round(3.0 / dt))):
        p.step(dt, np.array([1e3]))
        q.append(p.joint_positions()[0])
    q = np.array(q)
    assert q.max() > q_max                        # it did reach the stop
    assert q.max() - q_max < bound                # bounded penetration, never through
    last = q[-int(round(1.0 / dt)):]              # the last second: pressed into the stop
    assert np.mean(last - q_max) == pytest.approx(tmax / k, rel=0.25)


@pytest.mark.parametrize('robot', ROBOTS)
def test_bounce_is_bounded_by_the_stated_restitution(robot):
    p = build_plant(robot)
    q_max, k, _, _ = limits_of(p)
    v_in = 5.0
    p.reset([q_max - 0.1], [v_in])
    e0, m0 = p.energy(), momentum(p)
    q, v = [], []
    for _ in range(3000):
        p.step(DT, np.zeros(1))
        q.append(p.joint_positions()[0])
        v.append(p.joint_velocities()[0])
    q, v = np.array(q), np.array(v)
    inside = q <= q_max
    hit = int(np.argmin(inside))
    leave = hit + int(np.argmax(inside[hit:]))
    assert hit > 0 and leave > hit
    assert -HUB_RESTITUTION * v_in < v[leave] < 0.0          # leaves, slower, backwards
    assert q.max() - q_max < np.sqrt(2 * e0 / k)               # bounded penetration
    assert -ARM_RESTITUTION * m0 < momentum(p) < 0.0            # the arm bounced back
    assert p.energy() < e0


@pytest.mark.parametrize('robot', ROBOTS)
def test_undamped_stop_conserves_energy(robot):
    """Predictor–corrector contact: with no stop and no link damping the energy after two
    hard bounces is the energy before (a start-of-step force would gain energy)."""
    p = variant(robot, stop_damping=0.0, link_zeta=0.0)
    q_max, *_ = limits_of(p)
    p.reset([q_max - 0.1], [5.0])
    e0 = p.energy()
    for _ in range(3000):
        p.step(DT, np.zeros(1))
    assert p.energy() == pytest.approx(e0, rel=2e-3)


@pytest.mark.parametrize('b', [1.0, 0.2])
@pytest.mark.parametrize('robot', ROBOTS)
def test_full_command_saturates_on_the_torque_speed_line(robot, b):
    """Joint viscous damping b and full command: the speed settles where the motor's line
    meets the damping, ω = τ_max ω_0 / (τ_max + b ω_0) (→ ω_0 as b → 0), and the motor
    torque there is b ω."""
    p = variant(robot, stops=False, link_zeta=0.3, joint_damping=b)
    _, _, tmax, w0 = limits_of(p)
    w_ss = tmax * w0 / (tmax + b * w0)
    p.reset([0.0])
    for _ in range(4000):
        p.step(DT, np.array([1e3]))
    assert p.joint_velocities()[0] == pytest.approx(w_ss, rel=1e-4)
    assert p.applied_torque()[0] == pytest.approx(b * w_ss, rel=1e-4)


@pytest.mark.parametrize('robot', ROBOTS)
def test_motor_never_drives_beyond_the_no_load_speed(robot):
    p = variant(robot, stops=False)
    _, _, tmax, w0 = limits_of(p)
    p.reset([0.0])
    for _ in range(2000):
        w = p.joint_velocities()[0]
        p.step(DT, np.array([1e3]))
        tau = p.applied_torque()[0]
        assert tau == pytest.approx(tmax * max(0.0, 1.0 - abs(w) / w0), abs=1e-9)


@pytest.mark.parametrize('robot', ROBOTS)
def test_torque_limits_hold_and_braking_keeps_the_full_limit(robot):
    p = variant(robot, stops=False)
    _, _, tmax, _ = limits_of(p)
    p.reset([0.0], [5.0])
    p.step(DT, np.array([-1e3]))          # braking a joint moving forwards
    assert p.applied_torque()[0] == -tmax
    p.reset([0.0], [-5.0])
    p.step(DT, np.array([-1e3]))          # driving it further backwards
    assert -tmax < p.applied_torque()[0] < 0.0
    p.reset([0.0])
    p.step(DT, np.array([1e3]))           # at rest: the stall torque
    assert p.applied_torque()[0] == tmax


def _free_run(p, pulses=True):
    """Small torques, a PZT voltage and a disturbance pulse; never near a limit."""
    out = []
    p.reset([0.2])
    for k in range(300):
        tau = np.array([0.2 if (k // 25) % 2 else -0.15])
        wrench = [Wrench('link', np.array([0.0, 0.3, 0.0]), np.zeros(3))]
        if pulses and 100 <= k < 104:
            p.step(DT, tau, None, wrench)
        elif pulses and k == 200:         # a long caller step: no split without contact
            p.step(0.01, tau, None, wrench)
        elif k % 3:
            p.step_n(DT, 4, tau, np.array([20.0]) if p.pzt_names else None)
        else:
            for _ in range(4):
                p.step(DT, tau)
        out.append(np.concatenate([p.state(), p.strain(), p.tip_acceleration(),
                                   p.applied_torque()]))
    return np.array(out)


@pytest.mark.parametrize('robot', ROBOTS)
def test_without_contact_the_run_is_bit_for_bit_the_unlimited_run(robot):
    limited = _free_run(build_plant(robot))
    free = _free_run(variant(robot, stops=False, speed=False))
    assert np.array_equal(limited, free)


@pytest.mark.parametrize('robot', ROBOTS)
def test_step_n_equals_n_steps_in_contact(robot):
    a, b = build_plant(robot), build_plant(robot)
    q_max, *_ = limits_of(a)
    for p in (a, b):
        p.reset([q_max - 0.02], [3.0])
    for _ in range(10):
        a.step_n(DT, 40, np.array([20.0]))
        for _ in range(40):
            b.step(DT, np.array([20.0]))
        assert np.array_equal(a.state(), b.state())
        assert np.array_equal(a.applied_torque(), b.applied_torque())
    assert a.stop_torque()[0] < 0.0       # ended pressed into the stop


@pytest.mark.parametrize('robot', ROBOTS)
def test_reads_between_steps_do_not_change_the_contact(robot):
    a, b = build_plant(robot), build_plant(robot)
    q_max, *_ = limits_of(a)
    for p in (a, b):
        p.reset([q_max - 0.05], [4.0])
    for _ in range(400):
        a.step(DT, np.array([5.0]))
        a.joint_positions()
    b.step_n(DT, 400, np.array([5.0]))
    np.testing.assert_allclose(a.state(), b.state(), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize('robot', ROBOTS)
@pytest.mark.parametrize('edit,match', [
    (lambda d: d['joint']['stops'].update(position=[1.0, -1.0]),
     r'joint\.stops\.position = \[1\.0, -1\.0\]: expected \[min, max\] with min < max'),
    (lambda d: d['joint']['stops'].update(position=[1.0]),
     r'joint\.stops\.position = \[1\.0\]: expected 2 numbers'),
    (lambda d: d['joint']['stops'].pop('stiffness'), r'missing field joint\.stops\.stiffness'),
    (lambda d: d['joint']['stops'].update(stiffness=-5.0),
     r'joint\.stops\.stiffness = -5\.0: must be > 0'),
    (lambda d: d['joint']['stops'].update(stiffness=1e6),
     r'joint\.stops\.stiffness = 1e\+06: contact frequency \d+ Hz .* must be <= 100 Hz'),
    (lambda d: d['joint']['stops'].update(damping=-1.0),
     r'joint\.stops\.damping = -1\.0: must be >= 0'),
    (lambda d: d['actuator'].update(no_load_speed=0.0),
     r'actuator\.no_load_speed = 0\.0: must be > 0'),
    (lambda d: d['actuator'].update(no_load_speed='fast'),
     r"actuator\.no_load_speed = 'fast': expected a number"),
])
def test_bad_limit_fields_give_one_line_errors_naming_the_field(robot, edit, match):
    d = shipped(robot)
    edit(d)
    with pytest.raises(ConfigError, match=match) as err:
        build(robot, d)
    assert '\n' not in str(err.value)
    assert str(err.value).startswith(f'{robot}.yaml: ')


@pytest.mark.parametrize('robot', ROBOTS)
def test_limits_are_optional_in_a_robot_file(robot):
    p = variant(robot, stops=False, speed=False)
    assert not p.physical_limits.has_stops and not p.physical_limits.has_speed_limit
    assert p.position_limits.tolist() == [[-np.inf, np.inf]]
    assert p.velocity_limits.tolist() == [np.inf]
