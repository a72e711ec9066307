"""tudora3 (finite-segment; docs/architecture.md, Robots): frequencies, damping,
controllability, sensors."""
from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.errors import PlantInputError
from flexarm_nodes.models.kinematics import geometric_controllability
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.sim.free_decay import dominant_frequency
from flexarm_studies.finite_segment_study import joint_velocity_step

from .finite_segment_robots import tudora3_dict


@pytest.fixture(scope='module')
def plant():
    return build_plant('tudora3')


def _plane_frequencies(p, q):
    return {p._arm.elastic_links[li].name: w / (2 * np.pi) for w, li in p._plane_modes(q)}


def test_first_modes_of_both_planes(plant):
    f = _plane_frequencies(plant, np.zeros(3))
    print(f'straight arm: plane 1 {f["upper_arm"]:.3f} Hz, plane 2 {f["forearm"]:.3f} Hz')
    assert f['upper_arm'] == pytest.approx(2.5, rel=0.01)
    assert f['forearm'] == pytest.approx(4.0, rel=0.01)


def test_damping_ratio_of_first_modes_is_one_percent(plant):
    lin = plant.linearize(np.zeros(3))
    e = lin.elastic
    n = e.stop - e.start
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(lin.M[e, e], lin.K[e, e]),
                   -np.linalg.solve(lin.M[e, e], lin.D[e, e])]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))][:2]
    zeta = -lam.real / np.abs(lam)
    print(f'clamped modes {np.abs(lam) / 2 / np.pi} Hz, damping ratios {zeta}')
    assert zeta == pytest.approx([0.01, 0.01], rel=0.02)


def test_geometric_controllability_from_chain(plant):
    chain = plant.kinematics()
    assert chain.planes == ('upper_arm', 'forearm')
    for q2 in (0.0, -np.pi / 4, -np.pi / 2, 0.6):
        F = geometric_controllability(chain, [0.3, q2, 1.1])
        assert F[0, 0] == pytest.approx(abs(np.cos(q2)), abs=1e-12)
        assert F[2, 1] == pytest.approx(1.0)
        assert F[1, 0] == pytest.approx(0.0, abs=1e-12)
        assert F[2, 0] == 0.0


def test_link1_strain_response_scales_with_cos_q2(plant):
    """Same joint-1 velocity step (0 → 0.5 rad/s at 1 rad/s²), arm straight (q3 = 0)."""
    peaks = {}
    for q2 in (0.0, -np.pi / 4, -np.pi / 2):
        peaks[q2] = joint_velocity_step(plant, [0.0, q2, 0.0]).peak_strain[0]
    ref = peaks[0.0]
    for q2, pk in peaks.items():
        print(f'q3 = 0, q2 = {q2:+.4f}: link-1 peak strain {pk:8.3f} µε, ratio '
              f'{pk / ref:.4f}, |cos q2| {abs(np.cos(q2)):.4f}')
        assert abs(pk - abs(np.cos(q2)) * ref) <= 0.1 * ref
    bent = joint_velocity_step(plant, [0.0, -np.pi / 2, np.pi / 2]).peak_strain[0]
    print(f'q3 = π/2, q2 = -π/2: link-1 peak strain {bent:8.3f} µε, ratio {bent / ref:.4f} '
          f'(geometric metric: 0)')
    assert bent > 0.05 * ref


def test_static_strain_offset_of_forearm_matches_gravity_moment(plant):
    plant.reset(np.zeros(3))
    eps = plant.strain()
    e = plant.spec.link('forearm').elastic
    tip = plant.spec.link('forearm').tip.mass
    x1 = e.spring_positions()[0]
    arm = e.length - x1
    moment = 9.81 * (e.density * e.area * arm * arm / 2 + tip * arm)
    expected = moment / e.EI * e.half_thickness * 1e6
    print(f'forearm static strain {eps[1]:.3f} µε, M(x1) c / EI = {expected:.3f} µε; '
          f'upper arm {eps[0]:.2e} µε')
    assert abs(eps[1]) == pytest.approx(expected, rel=0.01)
    assert abs(eps[0]) < 1e-6
    # standing still at static equilibrium: nothing moves
    for _ in range(200):
        plant.step_n(0.0005, 4, plant.gravity_torque())
    assert np.abs(plant.strain() - eps).max() < 1e-3
    assert np.abs(plant.joint_velocities()).max() < 1e-6


def test_linearized_frequency_matches_free_response(plant):
    """Joints held by a PD law every internal step; the linear model gets the same PD."""
    q0 = np.array([0.0, -np.pi / 4, np.pi / 3])
    kp, kd, dt = 4000.0, 60.0, 0.0005
    lin = plant.linearize(q0)
    j = lin.joints
    K, D = lin.K.copy(), lin.D.copy()
    K[j, j] += kp * np.eye(3)
    D[j, j] += kd * np.eye(3)
    n = lin.n
    A = np.block([[np.zeros((n, n)), np.eye(n)],
                  [-np.linalg.solve(lin.M, K), -np.linalg.solve(lin.M, D)]])
    lam = np.linalg.eigvals(A)
    freqs = np.sort(np.abs(lam[lam.imag > 0])) / (2 * np.pi)
    _, phi = lin.clamped_modes()
    grav = plant.gravity_torque(q0)
    for g, mode in ((0, 0), (1, 1)):
        plant.reset(q0)
        eta, _ = plant.elastic_state()
        plant.set_elastic_state(eta + 0.01 * phi[:, mode] / np.abs(phi[:, mode]).max())
        rec = []
        for _ in range(8000):
            tau = grav - kp * (plant.joint_positions() - q0) - kd * plant.joint_velocities()
            plant.step(dt, tau)
            rec.append(plant.strain()[g])
        f = dominant_frequency(rec, dt, 0.5)
        f_lin = freqs[np.argmin(np.abs(freqs - f))]
        print(f'gauge {g + 1}: free response {f:.4f} Hz, linearised {f_lin:.4f} Hz '
              f'(clamped {lin.clamped_modes()[0][mode]:.4f} Hz)')
        assert f == pytest.approx(f_lin, rel=0.01)


def test_accelerometer_matches_linear_maps(plant):
    q0 = np.array([0.2, -0.5, 0.8])
    plant.reset(q0)
    plant.step(1e-6, plant.gravity_torque(q0))        # hold torque: static equilibrium
    f0 = plant.tip_acceleration()
    # at rest the accelerometer reads −Rᵀ g: magnitude g
    assert np.linalg.norm(f0) == pytest.approx(9.81, rel=1e-6)
    lin = plant.linearize(q0)
    eta, _ = plant.elastic_state()
    dz = np.zeros(lin.n)
    dz[lin.elastic] = 1e-5 * np.linspace(1.0, -1.0, lin.n - 3)
    plant.set_elastic_state(eta + dz[lin.elastic])
    zdd = np.linalg.solve(lin.M, -lin.K @ dz)
    predicted = lin.C_accel_acc @ zdd + lin.C_accel_disp @ dz
    np.testing.assert_allclose(plant.tip_acceleration() - f0, predicted,
                               atol=1e-3 * np.abs(predicted).max())


def test_linear_strain_map(plant):
    q0 = np.array([0.0, -0.3, 0.4])
    plant.reset(q0)
    eps0 = plant.strain()
    lin = plant.linearize(q0)
    eta, _ = plant.elastic_state()
    dz = np.zeros(lin.n)
    dz[lin.elastic] = 1e-4 * np.arange(1, lin.n - 2)
    plant.set_elastic_state(eta + dz[lin.elastic])
    np.testing.assert_allclose(plant.strain() - eps0, lin.C_strain @ dz, rtol=1e-9)


def test_inputs_validated_and_clipped(plant):
    plant.reset()
    q = plant.joint_positions().copy()
    for bad in ([np.nan, 0, 0], [0, np.inf, 0], [1.0, 2.0]):
        with pytest.raises(PlantInputError, match='torque'):
            plant.step(0.002, np.array(bad))
    with pytest.raises(PlantInputError, match='no PZT'):
        plant.step(0.002, np.zeros(3), np.array([1.0]))
    with pytest.raises(PlantInputError, match='wrench.link'):
        plant.step(0.002, np.zeros(3), None, [Wrench('nope', np.zeros(3), np.zeros(3))])
    with pytest.raises(PlantInputError, match='dt'):
        plant.step(float('nan'), np.zeros(3))
    np.testing.assert_array_equal(plant.joint_positions(), q)
    plant.step(1e-7, np.array([1e6, -1e6, 5.0]))      # at rest: the torque–speed line is idle
    np.testing.assert_allclose(plant.applied_torque(),
                               [plant.torque_limits[0], -plant.torque_limits[1], 5.0],
                               rtol=1e-4)
    plant.step(0.002 - 1e-7, np.array([1e6, -1e6, 5.0]))
    assert plant.t == pytest.approx(0.002)


def test_disturbance_wrench_excites_link1(plant):
    plant.reset(np.zeros(3))
    grav = plant.gravity_torque()
    push = [Wrench('upper_arm', np.array([0.0, 5.0, 0.0]), np.zeros(3))]
    for _ in range(10):
        plant.step_n(0.0005, 4, grav, None, push)
    assert abs(plant.strain()[0]) > 5.0


def test_polylines_and_energy_terms(plant):
    plant.reset(np.zeros(3))
    lines = plant.arm_polylines(0.0)
    assert [ln.shape[1] for ln in lines] == [3, 3, 3]
    np.testing.assert_allclose(lines[1][-1], [0.5, 0.0, 0.3], atol=1e-12)
    np.testing.assert_allclose(lines[2][-1], [1.0, 0.0, 0.3], atol=1e-12)
    sag = plant.arm_polylines(1.0)[2][-1][2] - 0.3
    assert sag < -1e-3                                  # the forearm sags under gravity
    assert plant.arm_polylines(10.0)[2][-1][2] - 0.3 == pytest.approx(10 * sag, rel=0.05)


def test_urdf_round_trip_mass_matrix(plant):
    model = pin.buildModelFromXML(plant.urdf())
    assert model.nv == plant.nv
    assert list(model.names)[1:] == list(plant.model.names)[1:]
    x = np.linspace(-0.4, 0.6, plant.nv)
    M_urdf = pin.crba(model, model.createData(), x)
    M = pin.crba(plant.model, plant.model.createData(), x) - np.diag(plant.model.armature)
    np.testing.assert_allclose(np.triu(M_urdf), np.triu(M), atol=1e-9)


def test_channels_from_yaml(plant):
    assert [c.name for c in plant.gauge_channels] == ['gauge1', 'gauge2']
    assert plant.gauge_channels[0].noise_std == 0.5
    assert [c.name for c in plant.accel_channels] == ['tip_accel_x', 'tip_accel_y',
                                                      'tip_accel_z']
    assert plant.accel_frame == 'tip_accel'
    d = tudora3_dict()
    lim = [j['limits']['position'] for j in d['joints']]
    np.testing.assert_allclose(plant.position_limits, lim)
    np.testing.assert_allclose(plant.planner_velocity_limits, 0.5)
    np.testing.assert_allclose(plant.planner_acceleration_limits, 1.0)


def test_step_n_equals_repeated_step():
    a, b = build_plant('tudora3'), build_plant('tudora3')
    q0 = [0.3, -0.6, 0.9]
    for p in (a, b):
        p.reset(q0, [0.2, 0.0, -0.1])
    tau = a.gravity_torque(q0) + np.array([2.0, -1.0, 0.5])
    a.step_n(0.0005, 40, tau)
    for _ in range(40):
        b.step(0.0005, tau)
    np.testing.assert_allclose(a.joint_positions(), b.joint_positions(), rtol=0, atol=1e-14)
    np.testing.assert_allclose(a.strain(), b.strain(), rtol=0, atol=1e-10)
    assert a.t == pytest.approx(b.t)


def test_torque_change_updates_acceleration_consistently(plant):
    """A new torque at an unchanged state moves the acceleration by M⁻¹ S Δτ (cached M⁻¹);
    compare the accelerometer with an exact re-evaluation (reset-free ABA)."""
    q0 = np.array([0.1, -0.4, 0.7])
    plant.reset(q0)
    grav = plant.gravity_torque(q0)
    for _ in range(30):
        plant.step_n(0.0005, 4, grav + np.array([1.0, 0.5, -0.3]))
    plant.step_n(0.0005, 4, grav - np.array([3.0, 1.0, 1.0]))
    plant.step(1e-9, grav + np.array([5.0, -2.0, 1.0]))      # cached-M⁻¹ update
    cached = plant.tip_acceleration()
    plant._update_accel()                                      # exact ABA at the same state
    np.testing.assert_allclose(cached, plant.tip_acceleration(), atol=1e-3)


def test_table1_strain_feedback_gains_damp_both_planes():
    """[EAMPC] Table 1 gains (k_11 = 0.0022, k_32 = −0.0075 rad/s/µε) in the in-process
    cascade (PI velocity loop + strain feedback): residual vibration after a joint-1 move
    (plane 1) and a joint-3 move (plane 2) drops against the undamped cascade. Checks the
    gauge sign conventions of the robot file against the paper's gains."""
    from flexarm_nodes.control.cascade import LawSettings
    from flexarm_nodes.control.closed_loop import RunSpec, run_closed_loop

    p = build_plant('tudora3')
    gains = (0.0022, 0.0, 0.0, 0.0, 0.0, -0.0075)
    q0 = (-np.pi / 2, 0.0, np.pi / 2)
    for joint, gauge in ((0, 0), (2, 1)):
        def ref(t, joint=joint):
            v = np.zeros(3)
            v[joint] = 0.5 if t < 1.0 else 0.0
            return v
        amp = {}
        for law in ('off', 'strain_feedback'):
            settings = LawSettings(law=law, strain_gains=gains if law != 'off' else ())
            r = run_closed_loop(p, RunSpec(duration=3.0, q0=q0, reference=ref, law=settings))
            tail = r.strain[r.t > 2.0, gauge]
            amp[law] = np.ptp(tail)
        print(f'joint {joint + 1} move: gauge{gauge + 1} residual peak-to-peak after 2 s: '
              f'off {amp["off"]:.2f} µε, Table 1 strain feedback {amp["strain_feedback"]:.2f} µε')
        assert amp['strain_feedback'] < 0.5 * amp['off']
