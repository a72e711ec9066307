"""identified_model.py: the model file round-trips, predicts the torques, and a bad file is
one line naming the field."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.identified_model import (
    IdentifiedModel,
    InverseDynamics,
    inverse_dynamics,
    load,
    physical_model,
    save,
    to_yaml,
)
from flexarm_nodes.identification.regressor import random_states

from .conftest import rigid_torque


def _truth_model(truth, base, method: str) -> IdentifiedModel:
    d = truth.parameters(True)
    return IdentifiedModel('ind6', method, True, tuple(f'joint{j}' for j in range(1, 7)),
                           truth.thresholds, base.names, base.of(d),
                           d if method == 'consistent' else None, 100, 0.0)


@pytest.mark.parametrize('method', ['ols', 'consistent'])
def test_a_saved_file_loads_back_and_predicts_the_rigid_torques(method, truth, base, ind6,
                                                                tmp_path):
    path = save(tmp_path / 'm.yaml', _truth_model(truth, base, method))
    back = load(path)
    assert back.method == method and back.base_names == base.names
    if method == 'consistent':
        assert np.allclose(back.delta, truth.parameters(True), rtol=1e-12, atol=1e-12)
        assert np.allclose(base.of(back.delta), back.beta, rtol=1e-9, atol=1e-9)
    rng = np.random.default_rng(6)
    Q, QD, QDD = random_states(6, 20, rng, ind6.position_limits)
    tau = inverse_dynamics(path)(Q, QD, QDD)
    assert np.max(np.abs(tau - rigid_torque(truth, Q, QD, QDD))) < 1e-9
    one = InverseDynamics(back, truth.model)(Q[0], QD[0], QDD[0])
    assert one.shape == (6,) and np.allclose(one, tau[0])


def test_a_consistent_file_gives_a_physical_pinocchio_model(truth, base, ind6, tmp_path):
    import pinocchio as pin

    path = save(tmp_path / 'm.yaml', _truth_model(truth, base, 'consistent'))
    ident = load(path)
    m = physical_model(ident, truth.model)
    d = m.createData()
    rng = np.random.default_rng(8)
    Q, QD, QDD = random_states(6, 10, rng, ind6.position_limits)
    tau = np.array([pin.rnea(m, d, Q[k], QD[k], QDD[k]) + truth.friction.torque(QD[k])
                    for k in range(10)])   # pinocchio's RNEA adds armature · q̈ itself
    assert np.max(np.abs(tau - InverseDynamics(ident, truth.model)(Q, QD, QDD))) < 1e-9
    with pytest.raises(IdentificationError, match='only a consistent file'):
        physical_model(_truth_model(truth, base, 'ols'), truth.model)


@pytest.mark.parametrize(('edit', 'match'), (
    (lambda d: d.update(format='x'), r"format = 'x': expected 'flexarm-dynamics'"),
    (lambda d: d.update(version=9), r'version = 9: expected one of 1'),
    (lambda d: d.update(method='lasso'), r"method = 'lasso': expected one of ols, consistent"),
    (lambda d: d.pop('links'), r'links = None: expected a mapping'),
    (lambda d: d['links']['joint3'].update(mass='heavy'), r"links.joint3.mass = 'heavy'"),
    (lambda d: d['base'].update({'joint9.m': 1.0}), r"base: 'joint9.m': not a parameter"),
    (lambda d: d.update(joint_names=['a', 'b']),
     r'thresholds.stick_speed = .*: expected a list of 2'),
    (lambda d: d['thresholds'].update(stick_speed=[0.0] * 6), r'0 < stick_speed'),
))
def test_a_bad_file_is_one_line_naming_the_field(edit, match, truth, base, tmp_path):
    doc = to_yaml(_truth_model(truth, base, 'consistent'))
    edit(doc)
    path = tmp_path / 'bad.yaml'
    path.write_text(yaml.safe_dump(doc))
    with pytest.raises(IdentificationError, match=match) as err:
        load(path)
    assert str(err.value).startswith(str(path)) and '\n' not in str(err.value)


def test_a_missing_or_non_yaml_file_is_one_line(tmp_path):
    with pytest.raises(IdentificationError, match='No such file'):
        load(tmp_path / 'none.yaml')
    (tmp_path / 'x.yaml').write_text('a: [1,\n')
    with pytest.raises(IdentificationError, match=r'not valid YAML \(line'):
        load(tmp_path / 'x.yaml')
