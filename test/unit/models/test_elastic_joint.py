"""Physics of the joint-elastic plant (models/elastic_joint*.py) against closed forms and
pinocchio's rigid-body algorithms: the link equation is RNEA's, the stiff-joint limit is the
rigid robot with the rotors as armature, energy is conserved with damping and friction off,
and a single elastic joint rings at √(k (1/B + 1/J_l)) / 2π."""
import dataclasses
import math

import numpy as np
import pinocchio as pin
import pytest

from flexarm_nodes.errors import PlantInputError
from flexarm_nodes.models.elastic_joint_friction import PiecewiseFriction
from flexarm_nodes.models.elastic_joint_plant import ElasticJointPlant
from flexarm_nodes.models.elastic_joint_spec import parse_elastic_joint
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.spec import load_robot_fields
from flexarm_nodes.sim.free_decay import dominant_frequency

TEST_POSE = np.array([0.0, 1.1607, -0.5119, 0.0, 0.922, 0.0])


def ind6_spec(**changes):
    fields, _ = load_robot_fields('ind6')
    return dataclasses.replace(parse_elastic_joint(fields), **changes)


def test_link_torque_is_rigid_rnea_and_the_motor_balances_its_torque():
    """At any state: τ_s = RNEA(q, q̇, q̈) of the links and B θ̈ + f(θ̇) + τ_s = τ."""
    p = build_plant('ind6')
    rng = np.random.default_rng(3)
    dyn = p.dyn
    for _ in range(5):
        q = TEST_POSE + rng.normal(0, 0.3, 6)
        th = q + rng.normal(0, 2e-3, 6)
        v, w = rng.normal(0, 1.0, 6), rng.normal(0, 1.0, 6)
        tau = rng.normal(0, 50.0, 6)
        qdd, wd = dyn.accelerations(q, th, v, w, tau)
        ts = dyn.spring_torque(q, th, v, w)
        rnea = pin.rnea(dyn.model, dyn.model.createData(), q, v, np.array(qdd))
        np.testing.assert_allclose(rnea, ts, rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(dyn.B * wd + dyn.friction.torque(w) + ts, tau,
                                   rtol=1e-12, atol=1e-9)


def _rigid_motion(spec, q0, tau, t_end, h=2e-5):
    """The rigid robot (rotor inertia B as armature, the same friction on the joint):
    (B + M) q̈ + h(q, q̇) + f(q̇) = τ by pinocchio ABA and RK4."""
    plant = ElasticJointPlant(spec)
    model = pin.Model(plant.model)
    model.armature = plant.dyn.B.copy()
    data = model.createData()
    fr = plant.dyn.friction

    def acc(q, v):
        return np.array(pin.aba(model, data, q, v, tau - fr.torque(v)))

    q, v = np.array(q0, dtype=float), np.zeros(6)
    for _ in range(int(round(t_end / h))):
        k1q, k1v = v, acc(q, v)
        k2q, k2v = v + h / 2 * k1v, acc(q + h / 2 * k1q, v + h / 2 * k1v)
        k3q, k3v = v + h / 2 * k2v, acc(q + h / 2 * k2q, v + h / 2 * k2v)
        k4q, k4v = v + h * k3v, acc(q + h * k3q, v + h * k3v)
        q = q + h / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + h / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return q


def test_stiff_joints_tend_to_the_rigid_robot():
    """The same torque (holding torque + a step on every joint) for 0.15 s: the link angles
    of the elastic plant approach the rigid robot's (pinocchio ABA with the rotors as
    armature) as the stiffness grows, roughly like 1/K (measured: 5.4e-3, 6.0e-5, 5.6e-7 rad at
    K × 1, 100, 10⁴)."""
    base = ind6_spec()
    g = ElasticJointPlant(base).gravity_torque(TEST_POSE)
    tau = g + np.array([150.0, 200.0, 100.0, 20.0, 15.0, 8.0])
    t_end = 0.15
    q_rigid = _rigid_motion(base, TEST_POSE, tau, t_end)
    assert np.max(np.abs(q_rigid - TEST_POSE)) > 0.02           # it did move
    errors = []
    for scale in (1.0, 100.0, 10000.0):
        spec = dataclasses.replace(base, stiffness=base.stiffness * scale,
                                   damping=base.damping * math.sqrt(scale))
        p = ElasticJointPlant(spec)
        p.reset(TEST_POSE, static=False)          # undeflected, as the rigid robot starts
        p.step_n(5e-4, int(round(t_end / 5e-4)), tau)
        errors.append(float(np.max(np.abs(p.link_positions() - q_rigid))))
    print('max |q_elastic - q_rigid| [rad] at K x 1, 100, 10000:', errors)
    assert errors[0] > 10 * errors[1] > 100 * errors[2]
    assert errors[2] < 1e-5


def _energy_run(dt: float) -> tuple[float, float]:
    """(max |E(t) − E(0)|, spring + kinetic energy exchanged) [J] over 3 s, zero torque."""
    spec = ind6_spec(damping=np.zeros(6), friction=PiecewiseFriction.off(6))
    p = ElasticJointPlant(spec)
    p.reset(TEST_POSE, np.array([0.3, -0.2, 0.4, 1.0, -1.0, 2.0]))
    p.set_elastic_state(np.full(6, 0.004))
    e0 = p.energy()
    drift, moving = 0.0, []
    data = p.model.createData()
    for _ in range(300):
        p.step_n(dt, int(round(0.01 / dt)), np.zeros(6))
        drift = max(drift, abs(p.energy() - e0))
        moving.append(p.energy() - pin.computePotentialEnergy(p.model, data,
                                                              p.link_positions()))
    return drift, max(moving) - min(moving)


def test_energy_is_conserved_without_damping_and_friction():
    """Friction and spring damping off, zero torque, gravity on: from the test pose with the
    joints deflected and the motors turning, kinetic + gravity + spring energy stays within
    1e-4 of the energy exchanged (max − min of its kinetic + spring part) over 3 s at the
    plant's step, and the drift (RK4's numerical damping) falls at least 16× per halved step
    (fourth order or better)."""
    drift, scale = _energy_run(5e-4)
    drift2, _ = _energy_run(2.5e-4)
    print(f'energy drift {drift:.3g} J (half step {drift2:.3g} J) of {scale:.3g} J '
          f'exchanged over 3 s')
    assert scale > 100.0          # the arm fell and the joints rang
    assert drift < 1e-4 * scale
    assert drift2 < drift / 16


ONE_JOINT = """
name: one_joint
model: elastic_joint
gravity: [0.0, 0.0, -9.81]
joints:
  - name: joint1
    axis: [0.0, 0.0, 1.0]
    limits: {{position: [-3.0, 3.0], velocity: 5.0}}
    actuator: {{gear: {gear}, rotor_inertia: {jm}, torque_limit: 100.0}}
    elasticity: {{stiffness: {k}, damping: 0.0}}
    link:
      name: arm
      type: rigid
      body: {{mass: 2.0, com: [0.3, 0.0, 0.0], inertia: [0.001, 0.02, 0.02, 0, 0, 0]}}
"""


@pytest.mark.parametrize('gear, jm, k', [(100.0, 1e-4, 2000.0), (50.0, 2e-4, 8000.0)])
def test_single_elastic_joint_rings_at_its_closed_form(tmp_path, gear, jm, k):
    """A vertical joint (no gravity torque) with a 2 kg link: motors free, the deflection
    rings at f = √(k (1/B + 1/J_l)) / 2π with B = N² J_m and J_l = I_zz + m r²; motors
    locked, at √(k / J_l) / 2π. Linearised and measured by zero crossings of η(t)."""
    path = tmp_path / 'one.yaml'
    path.write_text(ONE_JOINT.format(gear=gear, jm=jm, k=k))
    p = build_plant(str(path))
    B, J = gear ** 2 * jm, 0.02 + 2.0 * 0.3 ** 2
    f_free = math.sqrt(k * (1 / B + 1 / J)) / (2 * math.pi)
    f_locked = math.sqrt(k / J) / (2 * math.pi)
    pm = p.pose_frequencies()[0]
    assert pm.free[0] == pytest.approx(f_free, rel=1e-9)
    assert pm.single_free[0] == pytest.approx(f_free, rel=1e-9)
    assert p.natural_frequencies()[0] == pytest.approx(f_locked, rel=1e-9)
    p.reset([0.0])
    p.set_elastic_state([0.01])
    dt, eta, n = 5e-4, [], int(round(10 / f_free / 5e-4))
    for _ in range(n):
        p.step(dt, np.zeros(1))
        eta.append(p.link_positions()[0] - p.joint_positions()[0])
    eta = np.array(eta)
    i = np.nonzero((eta[:-1] < 0) & (eta[1:] >= 0))[0]
    t_up = (i + 1 + eta[i] / (eta[i] - eta[i + 1])) * dt      # upward zero crossings
    f_measured = (len(t_up) - 1) / (t_up[-1] - t_up[0])
    print(f'one joint: measured {f_measured:.5f} Hz, closed form {f_free:.5f} Hz')
    assert f_measured == pytest.approx(f_free, rel=1e-4)


def test_held_arm_does_not_move_and_the_imu_reads_gravity():
    """Reset at rest at the test pose, the holding torque applied: nothing moves (the
    bumpless start of plant_sim + velocity_controller depends on it), the flange IMU
    reads −g in its frame and no angular velocity."""
    p = build_plant('ind6')
    p.reset(TEST_POSE)
    q_link = p.link_positions()
    p.step_n(5e-4, 2000, p.gravity_torque())
    assert np.max(np.abs(p.joint_positions() - TEST_POSE)) < 1e-9
    assert np.max(np.abs(p.link_positions() - q_link)) < 1e-9
    acc, omega = p.imu()
    assert np.linalg.norm(acc) == pytest.approx(9.81, rel=1e-9)
    assert acc[0] == pytest.approx(-9.81, abs=0.05)      # flange x (tool axis) points down
    assert np.max(np.abs(omega)) < 1e-9


def test_the_test_pose_puts_the_flange_at_the_papers_stop_point():
    """[Liang2024]'s P2 = (1317, 0, 294) mm, tool axis down (robot file `poses.test`)."""
    p = build_plant('ind6')
    d = p.model.createData()
    pin.framesForwardKinematics(p.model, d, TEST_POSE)
    M = d.oMf[p.model.getFrameId('flange_tip')]
    np.testing.assert_allclose(M.translation, [1.317, 0.0, 0.294], atol=2e-4)
    np.testing.assert_allclose(M.rotation[:, 0], [0.0, 0.0, -1.0], atol=2e-4)


def test_the_urdf_loads_in_pinocchio_with_the_plants_link_model():
    """robot_description through pinocchio's URDF parser: same joints, same mass matrix and
    gravity torque as the plant's link model (the rotors are not in URDF)."""
    p = build_plant('ind6')
    m = pin.buildModelFromXML(p.urdf())
    assert list(m.names)[1:] == list(p.joint_names)
    d = m.createData()
    q = TEST_POSE + 0.1
    M = pin.crba(m, d, q)
    M = np.triu(M) + np.triu(M, 1).T
    np.testing.assert_allclose(M, p.dyn.mass_matrix(q), rtol=1e-7, atol=1e-9)
    np.testing.assert_allclose(pin.computeGeneralizedGravity(m, d, q), p.dyn.gravity(q),
                               rtol=1e-7, atol=1e-6)


def test_the_integrator_resolves_the_fastest_rate_and_never_returns_nan():
    p = build_plant('ind6')
    assert 5e-4 / p.substeps(5e-4) * p.fastest_rate <= 1.0
    with pytest.raises(PlantInputError, match=r'torque = \[nan'):
        p.step(5e-4, np.full(6, np.nan))
    p.reset(TEST_POSE)
    p.step_n(5e-4, 200, np.array([500.0, -700.0, 300.0, 80.0, -80.0, 40.0]))  # full torque
    assert np.all(np.isfinite(p.joint_positions())) and np.all(np.isfinite(p.imu()[0]))


@pytest.mark.parametrize('mode', [0, 1])
def test_locked_modes_at_the_test_pose_ring_at_their_linearised_frequency(mode):
    """Free decay of the full nonlinear plant (gravity on, friction and damping off) with
    the motors locked (rotor inertia × 1e8) and the holding torque applied, from the test
    pose with the joints deflected along mode φ_i: the deflection rings at the linearised
    clamped frequency (7.90 and 8.83 Hz, `flexarm robots ind6`)."""
    spec = ind6_spec(damping=np.zeros(6), friction=PiecewiseFriction.off(6))
    p = ElasticJointPlant(spec)
    lin = p.linearize(TEST_POSE)
    hz, phi = lin.clamped_modes()
    p.dyn.B = p.dyn.B * 1e8           # locked motors
    p.reset(TEST_POSE)
    rest = p.elastic_rest()
    shape = phi[:, mode] / np.max(np.abs(phi[:, mode]))
    p.set_elastic_state(rest + 1e-3 * shape)
    j = int(np.argmax(np.abs(shape)))
    hold = p.gravity_torque()
    dt, rec = 5e-4, []
    for _ in range(int(round(16 / hz[mode] / dt))):
        p.step(dt, hold)
        rec.append(p.link_positions()[j] - p.joint_positions()[j])
    f = dominant_frequency(rec, dt, f_min=0.5 * hz[mode])
    print(f'mode {mode + 1}: free decay {f:.4f} Hz, linearised {hz[mode]:.4f} Hz')
    assert f == pytest.approx(hz[mode], rel=2e-3)
