"""fem_link / FEM plant: closed forms, IIRS vs full model, energy, exact integration, config."""
import copy

import numpy as np
import pytest
import scipy.linalg
import yaml

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models import beam, fem_plant
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.sensors import SensorBank
from flexarm_nodes.models.spec import Fields, load_robot_fields

L, B, T, E, RHO = 0.65, 0.03, 0.002, 7.0e10, 2700.0
EI, RHOA = E * B * T**3 / 12, RHO * B * T


def shipped():
    fields, _ = load_robot_fields('fem_link')
    return copy.deepcopy(fields.data)


def uniform(mass=0.0, inertia=0.0, zeta=(0.0, 0.0), elements=20):
    d = shipped()
    d['link']['sections'] = [dict(name='strip', elements=elements, length=L, width=B,
                                  thickness=T, modulus=E, density=RHO)]
    d['link']['payload'] = dict(mass=mass, inertia=inertia)
    d['link']['damping'] = dict(zeta=list(zeta))
    d['pzt'] = []
    d['reduction'] = {'masters': [{'node': elements, 'dof': 'deflection'},
                                  {'node': elements, 'dof': 'slope'}]}
    d['gauges'][0]['position'] = 0.01
    return fem_plant.build(Fields(d, '', 'test.yaml'), None, 0)


@pytest.mark.parametrize('mass,inertia', [(0.0, 0.0), (0.05, 0.0), (0.1, 2e-4)])
def test_clamped_frequencies_match_characteristic_equation(mass, inertia):
    f = uniform(mass, inertia).natural_frequencies()
    closed = beam.natural_frequencies(3, L, EI, RHOA, mass, inertia)
    err = np.abs(f / closed - 1)
    print('FEM (20 el.) vs closed form [Hz]', f, closed, 'err %', 100 * err)
    assert np.all(err < 0.005)


def test_static_tip_deflection_under_tip_load():
    p = uniform()
    lin = p.linearize()
    Q = p.generalized_forces([Wrench('link', np.array([0.0, 0.2, 0.0]), np.zeros(3))])
    e = lin.elastic
    q = np.linalg.solve(lin.K[e, e], Q[e])
    assert q[-2] == pytest.approx(beam.static_tip_deflection(0.2, L, EI), rel=0.02)


def test_energy_is_conserved_without_damping_and_inputs():
    p = uniform(mass=0.05)
    p.reset(q0=[0.2], dq0=[0.5])
    disp = np.zeros(40)
    disp[-2], disp[-1] = 0.01, 0.02
    p.set_elastic_state(disp)
    e0 = p.energy()
    es = []
    for k in range(20000):
        p.step(0.0005, np.zeros(1))
        if k % 500 == 0:
            es.append(p.energy())
    es.append(p.energy())
    assert p.t == pytest.approx(10.0)
    assert np.max(np.abs(np.array(es) / e0 - 1)) < 1e-3


def test_rayleigh_coefficients_hit_the_target_ratios():
    p = build_plant('fem_link')
    e = slice(1, p.n)
    w = np.sqrt(scipy.linalg.eigh(p.K[e, e], p.M[e, e], eigvals_only=True)[:2])
    zeta = p.alpha / (2 * w) + p.beta * w / 2
    np.testing.assert_allclose(zeta, [0.01, 0.01], rtol=1e-6)


def iirs_errors(clamped):
    p = build_plant('fem_link')
    lin, red = p.reduced_model(clamped=clamped)
    if clamped:
        e = slice(1, p.n)
        full = scipy.linalg.eigh(p.K[e, e], p.M[e, e], eigvals_only=True)[:3]
        r = np.sort(scipy.linalg.eigh(lin.K, lin.M, eigvals_only=True))[:3]
    else:
        full = scipy.linalg.eigh(p.K, p.M, eigvals_only=True)[1:4]
        r = np.sort(scipy.linalg.eigh(lin.K, lin.M, eigvals_only=True))[1:4]
    return full, r, 100 * np.abs(r / full - 1), red


@pytest.mark.parametrize('clamped', [True, False])
def test_iirs_4dof_reproduces_the_first_three_eigenvalues(clamped):
    full, r, err, red = iirs_errors(clamped)
    print(f'IIRS clamped={clamped}: full {full}, reduced {r}, error % {err}, '
          f'iterations {red.iterations}')
    assert red.T.shape[1] == 4 + (not clamped)
    assert err[0] < 1e-4 and err[1] < 1e-3 and err[2] < 0.05


def test_iirs_is_exact_with_well_spread_masters_and_guyan_is_not():
    from flexarm_nodes.models.iirs import iirs
    p = build_plant('fem_link')
    e = slice(1, p.n)
    M, K = p.M[e, e], p.K[e, e]
    masters = [18, 28, 38, 39]
    full = scipy.linalg.eigh(K, M, eigvals_only=True)[:4]
    g = iirs(M, K, masters, max_iterations=0)
    it = iirs(M, K, masters, max_iterations=200, tol=1e-13)
    eg = np.sort(scipy.linalg.eigh(g.K, g.M, eigvals_only=True))
    ei = np.sort(scipy.linalg.eigh(it.K, it.M, eigvals_only=True))
    assert it.converged
    np.testing.assert_allclose(ei, full, rtol=1e-8)
    assert np.max(np.abs(eg / full - 1)) > 1e-3


def test_pzt_and_tip_inputs_live_on_masters():
    p = build_plant('fem_link')
    lin, red = p.reduced_model()
    assert lin.B.shape == (5, 2) and lin.B[0, 0] == pytest.approx(1.0)
    bv = p.B[:, 1]
    nz = np.nonzero(bv)[0]
    assert set(nz.tolist()) <= {0, *[m for m in red.masters]}


def test_step_matches_linear_model_state_space_exactly():
    p = build_plant('fem_link')
    disp = np.zeros(40)
    disp[-2] = 0.01
    p.set_elastic_state(disp)
    x0 = p.state()
    A, Bc = p.linearize().state_space()
    for k in range(200):
        p.step(0.0005, np.zeros(1), substeps=2 if k % 2 else 1)
    t = p.t
    np.testing.assert_allclose(p.state(), scipy.linalg.expm(A * t) @ x0, atol=1e-9)


def test_tip_acceleration_is_specific_force_in_sensor_frame():
    p = build_plant('fem_link')
    for _ in range(300):
        p.step(0.0005, np.array([2.0]))
    lin = p.linearize()
    x = p.state()
    z, v = x[:p.n], x[p.n:]
    zdd = np.linalg.solve(lin.M, lin.B[:, 0] * 2.0 - lin.D @ v - lin.K @ z)
    a = p.tip_acceleration()
    assert a[1] == pytest.approx(lin.C_accel_acc[1] @ zdd, rel=1e-6)
    assert a[2] == pytest.approx(9.81)
    assert a[0] == pytest.approx(-0.87 * v[0] ** 2)        # centripetal, along the link
    # and it is the derivative of the tip's transverse velocity
    h = 1e-5
    vt0 = lin.C_accel_acc[1] @ v
    p.step(h, np.array([2.0]))
    vt1 = lin.C_accel_acc[1] @ p.state()[p.n:]
    assert (vt1 - vt0) / h == pytest.approx(a[1], rel=1e-2)
    assert [c.name for c in p.accel_channels] == ['tip_accel_x', 'tip_accel_y', 'tip_accel_z']


def test_accelerometer_bank_is_reproducible():
    p = build_plant('fem_link')
    a = SensorBank(p.accel_channels, np.random.default_rng(7)).measure(np.array([1.0, 2, 3]))
    b = SensorBank(p.accel_channels, np.random.default_rng(7)).measure(np.array([1.0, 2, 3]))
    np.testing.assert_array_equal(a, b)
    big = SensorBank(p.accel_channels, np.random.default_rng(7)).measure(np.full(3, 1e4))
    np.testing.assert_array_equal(big, np.full(3, 490.0))


def test_torque_limit_and_polyline():
    p = build_plant('fem_link')
    p.step(0.001, np.array([100.0]))
    assert p.applied_torque()[0] == pytest.approx(30.0)
    pl = p.arm_polylines(5.0)[0]
    assert pl.shape == (22, 3)
    assert np.linalg.norm(pl[-1, :2]) == pytest.approx(0.87, rel=1e-3)


@pytest.mark.parametrize('path,value,field', [
    (('link', 'sections', 1, 'elements'), 0, 'link.sections[1].elements'),
    (('link', 'sections', 0, 'thickness'), -0.006, 'link.sections[0].thickness'),
    (('pzt', 0, 'end_node'), 1, 'pzt[0].end_node'),
    (('reduction', 'masters', 0, 'dof'), 'twist', 'reduction.masters[0].dof'),
    (('reduction', 'masters', 2, 'node'), 21, 'reduction.masters[2].node'),
    (('link', 'damping', 'zeta'), [0.01, 1.5], 'link.damping.zeta'),
    (('accelerometer', 'noise_std'), -1.0, 'accelerometer.noise_std'),
])
def test_malformed_robot_file_names_the_field(tmp_path, path, value, field):
    d = shipped()
    node = d
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    f = tmp_path / 'bad_fem.yaml'
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(ConfigError) as err:
        build_plant(str(f))
    msg = str(err.value)
    assert 'bad_fem.yaml' in msg and field in msg and repr(value) in msg


def test_urdf_names_joint_link_and_accelerometer_frame():
    import xml.etree.ElementTree as ET
    for robot, frame in (('fem_link', 'tip_accel'), ('piezo_link', None)):
        root = ET.fromstring(build_plant(robot).urdf())
        joints = {j.get('name'): j.get('type') for j in root.iter('joint')}
        links = {ln.get('name') for ln in root.iter('link')}
        assert joints['hub'] == 'continuous' and 'link' in links
        assert (frame in links) if frame else len(links) == 3


@pytest.mark.parametrize('robot', ['piezo_link', 'fem_link'])
def test_kinematics_gives_full_geometric_controllability(robot):
    from flexarm_nodes.models.kinematics import geometric_controllability
    p = build_plant(robot)
    chain = p.kinematics()
    assert chain.actuated == ('hub',) and chain.planes == ('link_plane',)
    np.testing.assert_allclose(geometric_controllability(chain, [0.7]), [[1.0]])


def test_reduced_model_is_a_consistent_linear_model():
    p = build_plant('fem_link')
    lin, _ = p.reduced_model()
    f, _ = lin.clamped_modes()
    np.testing.assert_allclose(f[:2], p.natural_frequencies()[:2], rtol=1e-3)
    A, Bc = lin.state_space()
    assert A.shape == (10, 10) and Bc.shape == (10, 2)
    assert lin.C_strain.shape == (1, 5) and lin.elastic_names == ('s1', 's4', 'd20', 's20')


def test_shipped_fem_link_matches_the_stepped_closed_form():
    p = build_plant('fem_link')
    f, closed = p.natural_frequencies(), p.closed_form_frequencies()
    print('fem_link FEM vs stepped-beam closed form [Hz]', f, closed)
    np.testing.assert_allclose(f, closed, rtol=0.005)

