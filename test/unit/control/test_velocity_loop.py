"""velocity_controller core: watchdog ramp, dropped ξ, trajectories, never a NaN."""
import numpy as np
import pytest

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.errors import TrajectoryRejected
from flexarm_nodes.control.limits import JointLimits
from flexarm_nodes.control.pi import PIVelocityLoop, gains_from_bandwidth
from flexarm_nodes.control.velocity_loop import VelocityController


def make(ref_timeout=0.2, damp_timeout=0.01, J=0.05):
    kp, ki = gains_from_bandwidth([J, J], 20.0, 1.0)
    pi = PIVelocityLoop(kp, ki, [50.0, 50.0])
    lim = JointLimits.build(2, -3.0, 3.0, 2.0, 4.0)
    return VelocityController(('a', 'b'), pi, lim, reference_timeout=ref_timeout,
                              damping_timeout=damp_timeout), J


def run(ctl, J, t0, t1, dt, q, v, feed=None):
    t = t0
    while t < t1 - 1e-12:
        if feed:
            feed(t)
        out = ctl.step(t, dt, q, v)
        assert np.all(np.isfinite(out.torque))
        v = v + dt * out.torque / J
        q = q + dt * v
        t += dt
    return q, v, out


def test_stale_reference_ramps_to_rest_within_timeout_plus_v_over_a():
    ctl, J = make()
    dt = 0.002
    q, v = np.zeros(2), np.zeros(2)
    mu = np.array([1.5, -1.0])
    q, v, out = run(ctl, J, 0.0, 1.0, dt, q, v, feed=lambda t: ctl.set_reference(t, mu))
    assert v == pytest.approx(mu, abs=0.02)
    # μ stops at t = 1.0 (last message at 1.0 - dt)
    deadline = 1.0 + 0.2 + 1.5 / 4.0
    q, v, out = run(ctl, J, 1.0, deadline + 0.05, dt, q, v)
    assert out.source == 'stale'
    assert np.all(np.abs(v) < 0.02)


def test_stale_damping_is_dropped():
    ctl, J = make()
    ctl.set_reference(0.0, np.zeros(2))
    ctl.set_damping(0.0, np.array([0.3, 0.0]))
    assert ctl.step(0.005, 0.002, np.zeros(2), np.zeros(2)).damping_used
    out = ctl.step(0.02, 0.002, np.zeros(2), np.zeros(2))
    assert not out.damping_used


def test_non_finite_state_never_reaches_the_torque():
    ctl, _ = make()
    ctl.set_reference(0.0, np.ones(2))
    out = ctl.step(0.0, 0.002, np.zeros(2), np.array([np.nan, 0.0]))
    assert np.all(np.isfinite(out.torque)) and ctl.nonfinite_outputs == 1


def test_trajectory_tracked_then_held_and_rejection_keeps_state():
    ctl, J = make()
    dt = 0.002
    T = 2.0
    t = np.linspace(0, T, 21)
    s = t / T
    p = np.outer(10 * s**3 - 15 * s**4 + 6 * s**5, [1.0, -0.5])
    v = np.outer((30 * s**2 - 60 * s**3 + 30 * s**4) / T, [1.0, -0.5])
    ctl.load_trajectory(Trajectory(('a', 'b'), t, p, v), 0.0, np.zeros(2))
    with pytest.raises(TrajectoryRejected):
        ctl.load_trajectory(Trajectory(('a', 'b'), t, p * 10, v), 0.0, np.zeros(2))
    q, vel, out = run(ctl, J, 0.0, T + 0.5, dt, np.zeros(2), np.zeros(2))
    assert out.source == 'hold'
    assert q == pytest.approx([1.0, -0.5], abs=2e-3)
    ctl.set_reference(T + 0.5, np.zeros(2))
    assert ctl.step(T + 0.5, dt, q, vel).source == 'reference'


def test_stop_ends_a_trajectory_and_brings_the_joints_to_rest_at_the_acceleration_limit():
    ctl, J = make(ref_timeout=0.0)
    dt = 0.002
    T = 4.0
    t = np.linspace(0.0, T, 41)
    traj = Trajectory(('a', 'b'), t, np.outer(t / T, [2.0, -2.0]))   # 0.5 rad/s ramps
    ctl.load_trajectory(traj, 0.0, np.zeros(2))
    q, v, _ = run(ctl, J, 0.0, 1.0, dt, np.zeros(2), np.zeros(2))
    assert v == pytest.approx([0.5, -0.5], abs=0.03)
    ctl.stop(1.0)
    assert ctl.executor.active is None
    cmds = []
    tk = 1.0
    for _ in range(250):
        out = ctl.step(tk, dt, q, v)
        cmds.append(out.v_cmd.copy())
        v = v + dt * out.torque / J
        q = q + dt * v
        tk += dt
    cmds = np.array(cmds)
    # the command falls at a_max = 4 rad/s² (0.5 rad/s in 0.125 s), then stays zero
    assert np.max(np.abs(np.diff(cmds, axis=0))) <= 4.0 * dt + 1e-12
    assert np.all(cmds[80:] == 0.0)
    assert v == pytest.approx([0.0, 0.0], abs=0.01)
    assert out.source == 'reference'
