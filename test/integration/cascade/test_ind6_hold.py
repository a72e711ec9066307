"""ind6 (joint-elastic six-axis arm) over DDS: plant_sim + velocity_controller in lockstep
hold the arm still against gravity from the first step at the test pose (bumpless start,
docs/safety.md): the motors do not move, the flange IMU does not ring, and the first motor
command is already the holding torque; the controller's trajectory mode executes a planned
six-joint trajectory."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.models.registry import build_plant

from .conftest import run_until, series, wait_for_plant

pytestmark = pytest.mark.ros

TEST_POSE = [0.0, 1.1607, -0.5119, 0.0, 0.922, 0.0]
SIM_S = 2.0


def test_ind6_is_held_still_against_gravity_from_start(procs, probe, extra):
    extra.listen('motor_effort')
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'ind6', 'clock_mode': 'lockstep', 'initial_q': TEST_POSE,
        'marker_rate': 0.0, 'stop_after': SIM_S})
    wait_for_plant(probe, keys=('joint_states', 'tip_accel'))
    procs.start_node('vc', 'velocity_controller', params={'robot': 'ind6', 'lockstep': True})
    run_until(probe, SIM_S)
    js = probe.msgs['joint_states']
    t, _ = series(js, 'position', 0)
    assert t[0] == 0.0 and len(t) > 0.95 * SIM_S / 0.002
    q = np.stack([series(js, 'position', j)[1] for j in range(6)], 1)
    drift = np.max(np.abs(q - np.array(TEST_POSE)))
    acc = np.stack([series(probe.msgs['tip_accel'], 'accel', i)[1] for i in range(3)], 1)
    noise = build_plant('ind6').accel_channels[0].noise_std          # 0.02 m/s²
    spread = float(np.max(np.std(acc, axis=0)))
    shift = float(np.max(np.abs(acc[-250:].mean(0) - acc[:250].mean(0))))
    print(f'ind6 held {SIM_S} s: max motor motion {drift:.2e} rad, IMU std {spread:.3g} '
          f'm/s² (noise {noise:g}), mean shift first/last 0.5 s {shift:.2e} m/s²')
    assert drift < 1e-4                        # nothing moves (0.1 mrad)
    assert spread < 1.2 * noise                # no ringing above the IMU's own noise
    assert shift < 0.01
    hold = build_plant('ind6').gravity_torque(TEST_POSE)
    first = min(probe.msgs['motor_effort'], key=lambda m: (m.header.stamp.sec,
                                                           m.header.stamp.nanosec))
    np.testing.assert_allclose(np.array(first.effort), hold, atol=0.5)


def accepted(probe) -> bool:
    return any(e.name == 'velocity_controller' and e.message.startswith('trajectory accepted')
               for s in probe.msgs['status'] for e in cv.read_status(s))


def quintic6(q0, dq, T: float, n: int = 31) -> Trajectory:
    """Rest-to-rest quintic q0 → q0 + dq in T on all six joints."""
    t = np.linspace(0.0, T, n)
    s = (t / T)[:, None]
    dq = np.asarray(dq, dtype=float)[None, :]
    return Trajectory(tuple(f'joint{i + 1}' for i in range(6)), t,
                      np.asarray(q0)[None, :] + dq * (10 * s**3 - 15 * s**4 + 6 * s**5),
                      dq * (30 * s**2 - 60 * s**3 + 30 * s**4) / T,
                      dq * (60 * s - 180 * s**2 + 120 * s**3) / T**2)


def test_ind6_executes_a_planned_trajectory(procs, probe, extra):
    """A six-joint quintic from the test pose, stamped to start at 0.5 s (sim time), sent
    on trajectory_command until accepted: nothing moves before it starts and the motors
    end at its goal."""
    dq = [0.3, -0.2, 0.2, 0.3, 0.3, 0.5]
    traj = extra.publisher('trajectory_command')
    damp = extra.publisher('damping_velocity')
    # paced by the probe: the controller waits for damping_velocity(t_k), which the probe
    # answers (ξ = 0) to every joint_states(t_k) once the trajectory is accepted, so the
    # lockstep graph holds t_0 until then (the plant resends the t_0 set while it waits) and
    # the probe hears every sample from t_0
    procs.start_node('vc', 'velocity_controller', params={
        'robot': 'ind6', 'lockstep': True, 'status_period': 0.1, 'wait_for_damping': True})
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'ind6', 'clock_mode': 'lockstep', 'initial_q': TEST_POSE,
        'marker_rate': 0.0, 'stop_after': 3.0})
    assert probe.spin_until(lambda: traj.get_subscription_count() > 0
                            and damp.get_subscription_count() > 0, 60)
    # a trajectory before the controller has heard a joint state is rejected (it does not
    # know where the arm is): resent until accepted
    msg = cv.make_joint_trajectory(quintic6(TEST_POSE, dq, 1.5), stamp_ns=500_000_000)
    for _ in range(60):
        traj.publish(msg)
        if probe.spin_until(lambda: accepted(probe), 1.0):
            break
    assert accepted(probe), 'velocity_controller never reported the trajectory accepted'
    names = build_plant('ind6').joint_names
    probe.on('joint_states', lambda m: damp.publish(cv.make_joint_state(
        names, cv.stamp_to_ns(m.header.stamp), velocity=[0.0] * 6)))
    run_until(probe, 3.0)
    js = probe.msgs['joint_states']
    t, _ = series(js, 'position', 0)
    q = np.stack([series(js, 'position', j)[1] for j in range(6)], 1)
    assert t[0] == 0.0
    assert np.max(np.abs(q[t < 0.49] - np.array(TEST_POSE))) < 1e-4
    goal = np.array(TEST_POSE) + dq
    err = np.max(np.abs(q[-1] - goal))
    err_half = np.max(np.abs(q[np.argmin(np.abs(t - 2.5))] - goal))
    print(f'ind6 trajectory: motor error {err_half:.2e} rad 0.5 s and {err:.2e} rad 1 s '
          f'after the end (worst joint {int(np.argmax(np.abs(q[-1] - goal))) + 1})')
    # the wrist joints creep in against the friction's sticking zone (docs/ind6.md)
    assert err < 3e-3 and err < 0.6 * err_half
    assert np.max(np.abs(q[-1, :3] - goal[:3])) < 1e-4       # the main axes are there
