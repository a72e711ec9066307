"""Geometric controllability by symbolic forward kinematics ([EAMPC] eqs. 9, 12, 19, 20)."""
import casadi as ca
import numpy as np
import pytest

from flexarm_nodes.models.kinematics import geometric_controllability
from flexarm_nodes.planning import controllability as ctrl
from flexarm_nodes.planning.errors import PlanningConfigError
from flexarm_nodes.planning.reference import tudora3_reference_chain
from flexarm_nodes.planning.settings import MpcSettings


@pytest.fixture(scope='module')
def chain():
    return tudora3_reference_chain()


def test_symbolic_metric_matches_numeric_forward_kinematics(chain):
    _, F = ctrl.geometric_functions(chain, ((0, 0),), 1e-3)
    rng = np.random.default_rng(1)
    for q in rng.uniform(-3, 3, (20, 3)):
        np.testing.assert_allclose(np.array(F(ca.DM(q))), geometric_controllability(chain, q),
                                   atol=1e-12)


def test_pairs_reduce_to_eq20_for_tudora(chain):
    s = MpcSettings()
    assert ctrl.select_pairs(chain, s.x_min, s.x_max) == ((0, 0),)


def test_cost_is_eq20(chain):
    eps = 1e-3
    c_C, _ = ctrl.geometric_functions(chain, ((0, 0),), eps)
    for q2 in np.linspace(-4, 0.8, 25):
        q = np.array([0.3, q2, -1.1])
        assert float(c_C(ca.DM(q))) == pytest.approx(1 - np.sqrt(np.cos(q2) ** 2 + eps),
                                                      abs=1e-12)


def test_f11_is_abs_cos_q2_and_f32_is_one(chain):
    _, F = ctrl.geometric_functions(chain, ((0, 0),), 1e-3)
    F_val = np.array(F(ca.DM([0.7, -0.4, 1.3])))
    assert F_val[0, 0] == pytest.approx(abs(np.cos(-0.4)))
    assert F_val[2, 1] == pytest.approx(1.0)
    assert F_val[1, 0] == pytest.approx(0.0, abs=1e-12)


def test_explicit_pairs_are_checked():
    with pytest.raises(PlanningConfigError, match='plane index'):
        ctrl.check_pairs(((0, 5),), 3, 2)


def test_tip_position_of_straight_arm(chain):
    tip = ctrl.tip_function(chain)
    # q = 0: links along x, base 0.25 m up, 1.0 m reach
    np.testing.assert_allclose(np.array(tip(ca.DM([0, 0, 0]))).ravel(), [1.0, 0, 0.25],
                               atol=1e-12)
