"""Gravity feed-forward (control/gravity.py) and its use in the PI loop: the arm is held from
the first cycle, the integrator carries only what the model misses."""
import numpy as np
import pytest

from flexarm_nodes.control.errors import ControlConfigError
from flexarm_nodes.control.gravity import GravityFeedForward
from flexarm_nodes.control.limits import JointLimits
from flexarm_nodes.control.pi import PIVelocityLoop
from flexarm_nodes.control.velocity_loop import VelocityController


def g_model(q):
    return np.array([0.0, -6.5 * np.cos(q[1]), -1.3 * np.cos(q[1] + q[2])])


def test_refreshes_only_when_the_joints_moved_more_than_the_refresh_distance():
    calls = []
    ff = GravityFeedForward(lambda q: (calls.append(1), g_model(q))[1], 3, refresh=0.01)
    q = np.array([0.0, -0.8, 1.6])
    first = ff(q).copy()
    ff(q + 0.005)
    assert len(calls) == 1 and np.array_equal(ff(q + 0.009), first)
    ff(q + 0.02)
    assert len(calls) == 2


def test_a_non_finite_model_value_keeps_the_last_good_torque():
    values = iter([np.ones(3), np.full(3, np.nan)])
    ff = GravityFeedForward(lambda q: next(values), 3, refresh=0.0)
    ff(np.zeros(3))
    assert np.array_equal(ff(np.ones(3)), np.ones(3))


def test_bad_refresh_is_refused():
    with pytest.raises(ControlConfigError):
        GravityFeedForward(g_model, 3, refresh=-1.0)


def test_pi_adds_the_feedforward_inside_the_torque_limit():
    pi = PIVelocityLoop([1.0, 1.0], [10.0, 10.0], [5.0, 5.0])
    tau = pi.update([0.0, 0.0], [0.0, 0.0], 0.002, feedforward=np.array([2.0, 9.0]))
    assert np.allclose(tau, [2.0, 5.0]) and np.allclose(pi.integral[0], 0.0)


def test_the_first_cycle_of_a_controller_with_feedforward_holds_the_arm():
    n = 3
    pi = PIVelocityLoop(np.full(n, 2.0), np.full(n, 50.0), np.full(n, 60.0))
    ctl = VelocityController(('j1', 'j2', 'j3'), pi, JointLimits.build(n, velocity_max=2.0,
                                                                       acceleration_max=80.0),
                             gravity=GravityFeedForward(g_model, n))
    q = np.array([-1.57, -0.785, 1.57])
    out = ctl.step(0.0, 0.002, q, np.zeros(n))
    assert np.allclose(out.torque, g_model(q))


def test_the_damping_velocity_is_bounded_by_xi_max():
    n = 3
    pi = PIVelocityLoop(np.full(n, 2.0), np.full(n, 50.0), np.full(n, 60.0))
    ctl = VelocityController(('j1', 'j2', 'j3'), pi, JointLimits.build(n, velocity_max=2.0,
                                                                       acceleration_max=80.0),
                             damping_velocity_max=0.5)
    ctl.set_damping(0.0, [0.0, 1.5, -3.0])
    out = ctl.step(0.0, 0.002, np.zeros(n), np.zeros(n))
    assert np.allclose(out.v_cmd, [0.0, 0.5, -0.5])


def test_a_step_after_a_gap_resumes_from_the_measured_velocity_without_a_kick():
    n = 3
    pi = PIVelocityLoop(np.full(n, 2.0), np.full(n, 500.0), np.full(n, 60.0))
    ctl = VelocityController(('j1', 'j2', 'j3'), pi, JointLimits.build(n, velocity_max=2.0,
                                                                       acceleration_max=80.0),
                             resume_gap=0.05, resume_dt=0.002)
    ctl.set_reference(0.0, [0.4, 0.0, 0.0])
    for k in range(50):                                   # running at 0.4 rad/s
        ctl.step(k * 0.002, 0.002, np.zeros(n), np.array([0.4, 0.0, 0.0]))
    ctl.set_reference(0.3, [0.4, 0.0, 0.0])
    # 0.2 s later the arm was braked to rest meanwhile: no integrator jump over the gap
    out = ctl.step(0.3, 0.2, np.zeros(n), np.zeros(n))
    assert ctl.resumes == 1 and abs(out.v_cmd[0]) <= 80.0 * 0.002 + 1e-12
    assert abs(out.torque[0]) < 1.0
