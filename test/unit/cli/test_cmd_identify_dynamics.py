"""`flexarm identify-dynamics`: bad input is exit 2 with one line and nothing written; the
identification from (patched) joint data writes a model file the planners can load."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from flexarm_nodes.cli import cmd_identify_dynamics as cmd
from flexarm_nodes.cli.main import main
from flexarm_nodes.identification.excitation import ExcitationSettings, FourierTrajectory
from flexarm_nodes.identification.identified_model import inverse_dynamics, load
from flexarm_nodes.identification.robot_model import robot_truth
from flexarm_nodes.models.registry import build_plant


def _one_line_exit_2(capsys, argv) -> str:
    assert main(argv) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and 'Traceback' not in captured.err
    return lines[0]


@pytest.mark.parametrize(('argv', 'expected'), (
    ([], 'give exactly one of BAG (identify), --excitation-out FILE or --study'),
    (['bag', '--study'], 'give exactly one of'),
    (['bag'], '--out FILE: required'),
    (['bag', '--out', '/nonexistent/dir/m.yaml'], 'folder /nonexistent/dir does not exist'),
    (['bag', '--out', '{tmp}/m.yaml', '--cutoff', '-1'],
     '--cutoff -1.0: expected a number in [0.1, 1000] Hz'),
    (['{tmp}/nobag', '--out', '{tmp}/m.yaml'], 'nobag'),
    (['bag', '--out', '{tmp}/m.yaml', '--robot', 'tudora3'],
     "robot 'tudora3': identify-dynamics needs a rigid-link robot"),
    (['--excitation-out', '{tmp}/e.yaml', '--harmonics', '1'],
     '--harmonics 1: expected an integer in [2, 20]'),
    (['--excitation-out', '{tmp}/e.yaml', '--start-pose', 'nosuch'],
     "--start-pose 'nosuch': expected one of zero, p1, test"),
    (['--excitation-out', '{tmp}/exists.yaml'], 'already exists (--force overwrites it)'),
))
def test_bad_input_is_one_line_and_exit_2(argv, expected, tmp_path, capsys):
    (tmp_path / 'exists.yaml').write_text('x')
    argv = ['identify-dynamics'] + [a.replace('{tmp}', str(tmp_path)) for a in argv]
    line = _one_line_exit_2(capsys, argv)
    assert expected in line
    assert not (tmp_path / 'm.yaml').exists() and not (tmp_path / 'e.yaml').exists()


def test_an_unknown_method_is_argparses_one_line_exit_2(capsys):
    with pytest.raises(SystemExit) as exc:
        main(['identify-dynamics', 'bag', '--method', 'lasso', '--out', 'x'])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "invalid choice: 'lasso'" in err[0]


@pytest.fixture(scope='module')
def rigid_run():
    """(t, θ, θ̇, τ) at 500 Hz of the robot file's rigid model along a Fourier trajectory,
    what a bag's joint_states would hold without elasticity or noise."""
    plant = build_plant('ind6')
    truth = robot_truth(plant)
    rng = np.random.default_rng(3)
    s = ExcitationSettings()
    a = rng.normal(size=(6, s.harmonics)) * 0.15
    b = rng.normal(size=(6, s.harmonics)) * 0.15
    a[:, -1] = -a[:, :-1].sum(axis=1)
    b[:, -1] = -(b[:, :-1] * np.arange(1, s.harmonics)).sum(axis=1) / s.harmonics
    traj = FourierTrajectory(3.0, a * 4, b * 4, np.asarray(plant.spec.poses['p1']))
    t = np.arange(0.0, 6.0, 0.002)
    q, qd, qdd = traj.evaluate(t)
    data = truth.model.createData()
    tau = np.array([pin.rnea(truth.model, data, q[k], qd[k], qdd[k]) + truth.rotor * qdd[k]
                    + truth.friction.torque(qd[k]) for k in range(t.size)])
    return t, q, qd, tau, truth


def test_identification_writes_a_model_file_the_planners_load(rigid_run, tmp_path,
                                                              monkeypatch, capsys):
    t, q, qd, tau, truth = rigid_run
    monkeypatch.setattr(cmd, '_joint_data', lambda bag, names: (t, q, qd, tau))
    out = tmp_path / 'model.yaml'
    assert main(['identify-dynamics', str(tmp_path), '--out', str(out), '--compare-robot']) == 0
    text = capsys.readouterr().out
    assert 'physically consistent' in text and 'vs the robot file' in text
    model = load(out)
    assert model.method == 'consistent' and model.delta is not None
    tau_hat = inverse_dynamics(out)(q[::50], qd[::50], np.gradient(qd, t, axis=0)[::50])
    # the file reproduces the rigid torques up to the filtering's edge effects
    inner = slice(2, -2)
    err = np.abs(tau_hat[inner] - tau[::50][inner])
    assert np.max(err) < 0.02 * np.max(np.abs(tau))
