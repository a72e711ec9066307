"""velocity_controller over DDS: (d) the reference watchdog brings every joint to rest within
timeout + v/a_max when μ stops mid-motion; malformed commands are ignored, counted on
`status` and never reach the plant; a bad trajectory is rejected with its reason and nothing
moves; a bad parameter value is refused with its reason."""
from __future__ import annotations

import math

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.values import Trajectory

from .conftest import run_until, series, wait_for_plant

pytestmark = pytest.mark.ros

NAMES = ('joint1', 'joint2', 'joint3')
TIMEOUT, A_MAX = 0.2, 1.0
MU = np.array([0.3, 0.2, -0.3])


def start(procs, probe, stop_after: float, **vc):
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'tudora3', 'clock_mode': 'lockstep', 'initial_q': [0.0, -0.5, 0.5],
        'marker_rate': 0.0, 'status_period': 0.1, 'stop_after': stop_after})
    wait_for_plant(probe)
    procs.start_node('vc', 'velocity_controller', params={
        'robot': 'tudora3', 'lockstep': True, 'reference_timeout': TIMEOUT,
        'acceleration_max': [A_MAX], 'status_period': 0.1, **vc})


def vc_status(probe) -> dict[str, str]:
    for m in reversed(probe.msgs['status']):
        for e in cv.read_status(m):
            if e.name == 'velocity_controller':
                return e.values
    return {}


def test_stale_reference_brings_every_joint_to_rest(procs, probe, extra):
    """Lockstep, paced by the test: the controller waits for damping_velocity(t_k), which the
    test publishes (ξ = 0) right after its command, so μ stops at a definite sim time."""
    start(procs, probe, 4.0, wait_for_damping=True)
    cmd = extra.publisher('velocity_commands')
    damp = extra.publisher('damping_velocity')
    t_stop = 1.5

    def command(msg):
        ns = cv.stamp_to_ns(msg.header.stamp)
        if ns / 1e9 < t_stop:
            cmd.publish(cv.make_float64_array(MU))
        damp.publish(cv.make_joint_state(NAMES, ns, velocity=[0.0, 0.0, 0.0]))

    assert probe.spin_until(lambda: cmd.get_subscription_count() > 0 and
                            damp.get_subscription_count() > 0, 30)
    probe.on('joint_states', command)
    run_until(probe, 4.0)
    t, _ = series(probe.msgs['joint_states'], 'velocity', 0)
    v = np.stack([series(probe.msgs['joint_states'], 'velocity', j)[1] for j in range(3)], 1)
    moving = (t > 1.0) & (t < t_stop)
    assert np.allclose(v[moving], MU, atol=0.03)          # it was following μ
    t_rest = t_stop + TIMEOUT + np.max(np.abs(MU)) / A_MAX
    settle = 0.25      # PI velocity-loop lag (8 Hz bandwidth) on top of the ramp
    late = t > t_rest + settle
    assert np.all(np.abs(v[late]) < 0.01), np.max(np.abs(v[late]))
    assert np.all(np.abs(v[(t > t_stop) & (t < t_stop + TIMEOUT - 0.02)] - MU) < 0.05)
    assert probe.spin_until(lambda: int(vc_status(probe).get('reference_stale_events', 0))
                            >= 1, 5)


def test_bad_commands_are_ignored_counted_and_nothing_moves(procs, probe, extra):
    """Paced by the test (the controller waits for its damping_velocity(t_k)), so the bad
    commands go out from the first steps on, whenever DDS matching completes."""
    start(procs, probe, 3.0, wait_for_damping=True)
    cmd = extra.publisher('velocity_commands')
    ref = extra.publisher('velocity_reference')
    traj = extra.publisher('trajectory_command')
    damp = extra.publisher('damping_velocity')
    sent = {'n': 0}

    def garbage(msg):
        ns = cv.stamp_to_ns(msg.header.stamp)
        if sent['n'] < 40:
            sent['n'] += 1
            cmd.publish(cv.make_float64_array([math.nan, 0.1, 0.1]))
            cmd.publish(cv.make_float64_array([0.1, 0.1]))
            ref.publish(cv.make_joint_state(['joint1', 'elbow', 'joint3'], ns,
                                            velocity=[0.1, 0.1, 0.1]))
            ref.publish(cv.joint_state_bytes(NAMES, ns, velocity=[0.1, 0.1, 0.1])[:-9])
        damp.publish(cv.make_joint_state(NAMES, ns, velocity=[0.0, 0.0, 0.0]))

    assert probe.spin_until(lambda: all(p.get_subscription_count() > 0
                                        for p in (cmd, ref, traj, damp)), 30)
    probe.on('joint_states', garbage)
    run_until(probe, 0.3)
    bad = Trajectory(NAMES, np.array([0.0, 0.5]), np.array([[0.0, -0.5, 0.5], [3.0, -0.5, 0.5]]))
    for _ in range(10):         # (re)sent until the controller has heard it
        traj.publish(cv.make_joint_trajectory(bad))
        if probe.spin_until(lambda: int(vc_status(probe).get('trajectories_rejected', 0)), 1.0):
            break
    run_until(probe, 3.0)
    assert sent['n'] == 40
    assert probe.spin_until(lambda: int(vc_status(probe).get(
        'velocity_commands_ignored_nonfinite', 0)) >= 10, 20), vc_status(probe)
    st = vc_status(probe)
    assert int(st['velocity_commands_ignored_length']) >= 10
    assert int(st['velocity_reference_ignored_unknown_name']) >= 10
    assert int(st['velocity_reference_ignored_malformed']) >= 10   # truncated CDR bytes
    why = st['velocity_reference_last_rejection']
    assert 'unknown name' in why or 'truncated' in why, why
    assert int(st['trajectories_rejected']) >= 1
    assert 'exceeds the limit' in st['trajectory_command_last_rejection']
    q = np.stack([series(probe.msgs['joint_states'], 'position', j)[1] for j in range(3)], 1)
    # nothing moved: only the few mrad a velocity loop sags under gravity at the start
    assert np.max(np.abs(q - [0.0, -0.5, 0.5])) < 1e-2
    v = np.stack([series(probe.msgs['joint_states'], 'velocity', j)[1] for j in range(3)], 1)
    assert np.max(np.abs(v[-100:])) < 5e-3
    efforts = [e for m in probe.msgs['joint_states'] for e in m.effort]
    assert all(math.isfinite(e) for e in efforts)


def test_bad_parameter_is_refused_with_reason(procs, probe):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters

    start(procs, probe, 0.0)
    cli = probe.node.create_client(SetParameters, '/flexarm/velocity_controller/set_parameters')
    assert probe.spin_until(lambda: cli.service_is_ready(), 60)

    def set_double(name, value):
        req = SetParameters.Request(parameters=[Parameter(name=name, value=ParameterValue(
            type=ParameterType.PARAMETER_DOUBLE, double_value=value))])
        fut = cli.call_async(req)
        assert probe.spin_until(fut.done, 30)
        return fut.result().results[0]

    r = set_double('reference_timeout', -1.0)
    assert not r.successful and 'out of range' in r.reason
    r = set_double('bandwidth_hz', 12.0)
    assert r.successful


def test_a_trajectory_before_any_joint_state_is_rejected(procs, probe, extra):
    """The controller does not know where the arm is until its first joint_states: a
    trajectory then would be planned from a guess (its first segment from q = 0)."""
    procs.start_node('vc', 'velocity_controller', params={'robot': 'tudora3',
                                                          'status_period': 0.1})
    traj = extra.publisher('trajectory_command')
    assert probe.spin_until(lambda: traj.get_subscription_count() > 0, 30)
    move = Trajectory(NAMES, np.array([0.5, 1.0]), np.array([[0.0, -0.5, 0.5], [0.1, -0.5, 0.5]]))
    for _ in range(20):         # (re)sent until the controller has heard it
        traj.publish(cv.make_joint_trajectory(move))
        if probe.spin_until(lambda: int(vc_status(probe).get('trajectories_rejected', 0)), 1.0):
            break
    st = vc_status(probe)
    assert int(st['trajectories_rejected']) >= 1
    assert 'no joint_states received yet' in st['trajectory_command_last_rejection']
