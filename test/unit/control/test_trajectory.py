"""Trajectory executor: feed-forward + correction, and every rejection leaves it unchanged."""
import numpy as np
import pytest

from flexarm_msgs_py.values import Trajectory
from flexarm_nodes.control.errors import TrajectoryRejected
from flexarm_nodes.control.limits import JointLimits
from flexarm_nodes.control.trajectory import TrajectoryExecutor

NAMES = ('j1', 'j2')


def quintic(T=0.5, qf=(np.pi / 2, 0.2), n=11):
    t = np.linspace(0, T, n)
    s = t / T
    qf = np.asarray(qf)
    p = np.outer(10 * s**3 - 15 * s**4 + 6 * s**5, qf)
    v = np.outer((30 * s**2 - 60 * s**3 + 30 * s**4) / T, qf)
    a = np.outer((60 * s - 180 * s**2 + 120 * s**3) / T**2, qf)
    return Trajectory(NAMES, t, p, v, a)


def executor():
    return TrajectoryExecutor(NAMES, JointLimits.build(2, -3.0, 3.0, 10.0, 80.0), k_pos=5.0)


def test_quintic_feedforward_matches_analytic_derivative():
    ex = executor()
    ex.load(quintic(), t_now=2.0, q_now=[0.0, 0.0])
    for tau in (0.05, 0.2, 0.37):
        qd, vd = ex.desired(2.0 + tau)
        s = tau / 0.5
        assert qd[0] == pytest.approx(np.pi / 2 * (10 * s**3 - 15 * s**4 + 6 * s**5), abs=1e-9)
        assert vd[0] == pytest.approx(np.pi / 2 * (30 * s**2 - 60 * s**3 + 30 * s**4) / 0.5,
                                      abs=1e-9)
        mu = ex.reference(2.0 + tau, qd - 0.01)
        assert mu == pytest.approx(vd + 5.0 * 0.01)
    assert not ex.running(2.6)
    assert ex.reference(3.0, [np.pi / 2, 0.2]) == pytest.approx([0, 0])


@pytest.mark.parametrize('make, reason', [
    (lambda t: Trajectory(NAMES, np.array([0, 0.3, 0.2]), np.zeros((3, 2))), 'increase'),
    (lambda t: Trajectory(('j1', 'elbow'), t.times, t.positions), "unknown joint 'elbow'"),
    (lambda t: Trajectory(NAMES, t.times, t.positions * 3), 'outside'),
    (lambda t: Trajectory(NAMES, t.times * 0.1, t.positions / 10, t.velocities,
                          t.accelerations), 'acceleration'),
    (lambda t: Trajectory(NAMES, t.times, t.positions + 0.5), 'first point'),
    (lambda t: Trajectory(NAMES, t.times, np.where(t.positions > 1, np.nan, t.positions)),
     'not finite'),
])
def test_rejections_name_the_reason_and_change_nothing(make, reason):
    ex = executor()
    good = quintic()
    active = ex.load(good, 0.0, [0.0, 0.0])
    with pytest.raises(TrajectoryRejected, match=reason):
        ex.load(make(good), 0.1, [0.0, 0.0])
    assert ex.active is active
    assert ex.rejected == 1 and reason.split()[0] in ex.last_reason


def test_first_time_after_zero_prepends_present_position():
    ex = executor()
    tr = Trajectory(NAMES, np.array([1.0, 2.0]), np.array([[0.1, 0.0], [0.2, 0.0]]))
    ex.load(tr, 0.0, [0.0, 0.0])
    assert ex.desired(0.0)[0] == pytest.approx([0.0, 0.0])
    assert ex.desired(2.0)[0] == pytest.approx([0.2, 0.0])
