"""The vectorised population simulation against flexarm's own loop and plant classes, one
individual at a time, and its closed-form residual tail."""
import numpy as np
import pytest

from flexarm_nodes.control.damping import DampingInput
from flexarm_nodes.control.limits import JointLimits, VelocityShaper
from flexarm_nodes.control.pi import PIVelocityLoop, gains_from_bandwidth
from flexarm_nodes.control.pzt_velocity import PztVelocityFeedback
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.batch_sim import BatchSpecError, LoopSpec, PiezoLinkBatch
from flexarm_nodes.offline.knot_move import KnotBasis, KnotMove


@pytest.fixture(scope='module')
def plant():
    return build_plant('piezo_link')


def one_at_a_time(plant, spec: LoopSpec, q_ref, v_ref):
    """The same loop through PIVelocityLoop, VelocityShaper, PztVelocityFeedback and the
    plant class itself (noise-free strain)."""
    plant.reset([0.0])
    J = float(np.diag(plant.M)[0])
    kp, ki = gains_from_bandwidth([J], spec.bandwidth_hz, spec.pi_damping)
    pi = PIVelocityLoop(kp, ki, [plant.torque_limit])
    shaper = VelocityShaper(JointLimits.build(1, velocity_max=spec.velocity_max,
                                              acceleration_max=spec.acceleration_max))
    law = PztVelocityFeedback([spec.pzt_gain], 1, 1, 1, spec.voltage_limit,
                              spec.derivative_cutoff_hz)
    n = plant.n
    rows = {k: [] for k in ('energy', 'strain', 'torque', 'voltage')}
    for k in range(len(q_ref)):
        x = plant.state()
        eta, deta = x[1:n], x[n + 1:]
        rows['energy'].append(0.5 * eta @ plant.K[1:, 1:] @ eta
                              + 0.5 * deta @ plant.M[1:, 1:] @ deta)
        strain = plant.strain()
        V = law.step(k * spec.dt, spec.dt, DampingInput(strain=strain)).pzt if spec.pzt \
            else np.zeros(1)
        th, w = plant.joint_positions(), plant.joint_velocities()
        mu = v_ref[k] + spec.k_pos * (q_ref[k] - th)
        v_cmd = shaper.shape(mu, np.zeros(1), th, spec.dt)
        tau = pi.update(v_cmd, w, spec.dt)
        plant.step(spec.dt, tau, V)
        for key, val in (('strain', strain[0]), ('torque', tau[0]), ('voltage', V[0])):
            rows[key].append(val)
    return {k: np.array(v) for k, v in rows.items()}


@pytest.mark.parametrize('pzt', [False, True])
def test_batch_equals_one_at_a_time_sample_for_sample(plant, pzt):
    spec = LoopSpec(pzt=pzt)
    move = KnotMove()
    t = np.arange(400) * spec.dt
    D = np.array([np.zeros(10), np.linspace(-0.05, 0.05, 10),
                  0.08 * np.sin(np.arange(10))])
    q, v, _ = KnotBasis(move, t).evaluate(D)
    r = PiezoLinkBatch(plant, spec).simulate(q, v)
    for i in range(len(D)):
        ref = one_at_a_time(plant, spec, q[i], v[i])
        for key in ('energy', 'strain', 'torque', 'voltage'):
            got = getattr(r, key)[i]
            scale = max(1.0, float(np.max(np.abs(ref[key]))))
            np.testing.assert_allclose(got, ref[key], rtol=0, atol=1e-9 * scale,
                                       err_msg=f'{key}, individual {i}')
    if pzt:          # the quintic saturates the PZT: the clipped branch is covered
        assert np.max(np.abs(r.voltage)) == pytest.approx(spec.voltage_limit)
        assert r.peak_voltage_command[0] > spec.voltage_limit


@pytest.mark.parametrize('pzt', [False, True])
def test_closed_form_tail_equals_the_long_simulation(plant, pzt):
    spec = LoopSpec(pzt=pzt)
    b = PiezoLinkBatch(plant, spec)
    move = KnotMove()
    basis = KnotBasis(move, np.arange(4000) * spec.dt)
    q, v, _ = basis.evaluate(np.zeros((1, 10)))
    short = b.simulate(q[:, :600], v[:, :600], record=False)
    long = b.simulate(q, v, record=False)
    assert not short.clipped_last[0]
    est = short.energy.sum() * spec.dt + b.tail_energy(short.final)[0]
    assert est == pytest.approx(long.energy.sum() * spec.dt, rel=1e-6)


def test_batch_rejects_bad_inputs(plant):
    b = PiezoLinkBatch(plant)
    with pytest.raises(BatchSpecError, match='same shape'):
        b.simulate(np.zeros((2, 5)), np.zeros((2, 4)))
    with pytest.raises(BatchSpecError, match='non-finite'):
        b.simulate(np.full((1, 3), np.nan), np.zeros((1, 3)))
    with pytest.raises(BatchSpecError, match='LtiSingleLinkPlant'):
        PiezoLinkBatch(build_plant('tudora3'))
    for bad in (dict(dt=0.0), dict(bandwidth_hz=float('nan')), dict(k_pos=-1.0),
                dict(voltage_limit=-5.0)):
        with pytest.raises(BatchSpecError, match=next(iter(bad))):
            LoopSpec(**bad)
