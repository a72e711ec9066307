"""`flexarm plan collocation --model FILE` with an identified-dynamics file: the NLP's torques
are the identified model's (offline/plan_collocation.py dynamics_source)."""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.identification.identified_model import FORMAT, IdentifiedModel, save
from flexarm_nodes.identification.regressor import random_states
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.plan_collocation import dynamics_source
from flexarm_nodes.planning.casadi_dynamics import NumericDynamics, RigidDynamics

from .conftest import rigid_torque


def _file(truth, base, method, tmp_path):
    d = truth.parameters(True)
    ident = IdentifiedModel('ind6', method, True, tuple(f'joint{j}' for j in range(1, 7)),
                            truth.thresholds, base.names, base.of(d),
                            d if method == 'consistent' else None, 100, 0.0)
    return str(save(tmp_path / f'{method}.yaml', ident))


def _evaluate(src, q, qd, qdd) -> np.ndarray:
    sym = ca.SX if src.expandable else ca.MX      # a numeric callback needs MX
    Q, QD, QDD = (sym.sym(k, 6) for k in ('q', 'qd', 'qdd'))
    f = ca.Function('tau', [Q, QD, QDD], [src.symbolic(Q, QD, QDD)])
    return np.asarray(f(q, qd, qdd)).reshape(-1)


@pytest.mark.parametrize('method', ['consistent', 'ols'])
def test_the_nlp_torques_are_the_identified_models(method, truth, base, ind6, tmp_path):
    src = dynamics_source(ind6, _file(truth, base, method, tmp_path))
    rng = np.random.default_rng(3)
    Q, QD, QDD = random_states(6, 3, rng, ind6.position_limits)
    for k in range(3):
        tau = _evaluate(src, Q[k], QD[k], QDD[k])
        if method == 'consistent':      # physical inertias and rotors; friction left out
            assert isinstance(src, RigidDynamics)
            want = rigid_torque(truth, Q[k:k + 1], QD[k:k + 1], QDD[k:k + 1]) \
                - truth.friction.torque(QD[k])
        else:                           # base-parameter torques, friction included
            assert isinstance(src, NumericDynamics)
            want = rigid_torque(truth, Q[k:k + 1], QD[k:k + 1], QDD[k:k + 1])
        assert np.max(np.abs(tau - want[0])) < 1e-6 * max(1.0, np.max(np.abs(want)))


def test_bad_model_files_are_one_line_errors(ind6, tmp_path):
    bad = tmp_path / 'dyn.yaml'
    bad.write_text(f'format: {FORMAT}\nversion: 999\n')
    with pytest.raises(ConfigError, match='--model'):
        dynamics_source(ind6, str(bad))
    with pytest.raises(ConfigError, match='--model'):
        dynamics_source(ind6, str(tmp_path / 'nope.yaml'))
    with pytest.raises(ConfigError, match='no rigid link model'):
        dynamics_source(build_plant('tudora3'))
