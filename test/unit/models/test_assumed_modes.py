"""piezo_link / assumed-mode plant: closed forms, energy, exact integration, config errors."""
import copy

import numpy as np
import pytest
import scipy.linalg
import yaml

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.errors import ConfigError, PlantInputError
from flexarm_nodes.models import assumed_modes_plant, beam
from flexarm_nodes.models.linear_response import quintic_residual
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.sensors import SensorBank
from flexarm_nodes.models.spec import Fields, load_robot_fields

L, B, T, E, RHO = 0.65, 0.03, 0.002, 7.0e10, 2700.0
EI, RHOA = E * B * T**3 / 12, RHO * B * T


def shipped():
    fields, _ = load_robot_fields('piezo_link')
    return copy.deepcopy(fields.data)


def uniform(tip_mass=0.0, tip_inertia=0.0, zeta=0.0, n_modes=3):
    d = shipped()
    d['pzt'] = []
    d['joint']['stops'] = None         # a free hub: the closed forms know no end stops
    d['link'].update(tip_mass=tip_mass, tip_inertia=tip_inertia, damping_ratio=zeta,
                     n_modes=n_modes)
    return assumed_modes_plant.build(Fields(d, '', 'test.yaml'), None, 0)


@pytest.mark.parametrize('tip_mass,tip_inertia', [(0.0, 0.0), (0.05, 0.0), (0.1, 2e-4)])
def test_clamped_frequencies_match_characteristic_equation(tip_mass, tip_inertia):
    f = uniform(tip_mass, tip_inertia).natural_frequencies()
    closed = beam.natural_frequencies(3, L, EI, RHOA, tip_mass, tip_inertia)
    err = np.abs(f / closed - 1)
    print('assumed modes vs closed form [Hz]', f, closed, 'err %', 100 * err)
    assert np.all(err < 0.01)


def test_shipped_first_mode_is_3_9_hz():
    p = build_plant('piezo_link')
    assert p.natural_frequencies()[0] == pytest.approx(3.9, abs=0.05)


def test_static_tip_deflection_under_tip_load():
    p = uniform()
    lin = p.linearize()
    P = 0.2
    Q = p.generalized_forces([Wrench('link', np.array([0.0, P, 0.0]), np.zeros(3))])
    e = lin.elastic
    eta = np.linalg.solve(lin.K[e, e], Q[e])
    z = np.concatenate([[0.0], eta])
    tip = (p.shape @ z)[-1]
    assert tip == pytest.approx(beam.static_tip_deflection(P, L, EI), rel=0.02)


def test_static_deflection_through_step_with_held_hub():
    d = shipped()
    d['pzt'] = []
    d['hub']['inertia'] = 1e9        # hub practically held
    d['link']['damping_ratio'] = 0.5
    p = assumed_modes_plant.build(Fields(d, '', 'test.yaml'), None, 0)
    w = [Wrench('link', np.array([0.0, 0.2, 0.0]), np.zeros(3))]
    for _ in range(200):
        p.step(0.05, np.zeros(1), None, w)
    tip = p.arm_polylines()[0][-1, 1]
    assert tip == pytest.approx(beam.static_tip_deflection(0.2, L, EI), rel=0.02)


def test_energy_is_conserved_without_damping_and_inputs():
    p = uniform(tip_mass=0.05)
    p.reset(q0=[0.3], dq0=[1.0])
    p.set_elastic_state([0.01, -0.002, 0.0005], [0.1, 0.0, 0.0])
    e0 = p.energy()
    es = []
    for _ in range(20000):
        p.step(0.0005, np.zeros(1))
        if _ % 500 == 0:
            es.append(p.energy())
    es.append(p.energy())
    assert p.t == pytest.approx(10.0)
    assert np.max(np.abs(np.array(es) / e0 - 1)) < 1e-3


def test_step_matches_linear_model_state_space_exactly():
    p = build_plant('piezo_link')
    p.reset()
    p.set_elastic_state([0.02, 0.0, 0.0])
    x0 = p.state()
    A, _ = p.linearize().state_space()
    for _ in range(1000):
        p.step(0.0005, np.zeros(1))
        if _ % 3 == 0:
            p.strain()                 # mixing reads with composed substeps
    np.testing.assert_allclose(p.state(), scipy.linalg.expm(A * 0.5) @ x0, atol=1e-10)


def test_free_response_frequency_matches_linearization():
    p = build_plant('piezo_link')
    p.reset()
    p.set_elastic_state([0.02, 0.0, 0.0])
    dt = 0.0005
    s = []
    for _ in range(8000):
        p.step(dt, np.zeros(1))
        s.append(p.strain()[0])
    s = np.array(s)
    up = np.nonzero((s[:-1] < 0) & (s[1:] >= 0))[0]
    f_meas = (len(up) - 1) / ((up[-1] - up[0]) * dt)
    A, _ = p.linearize().state_space()
    w = np.abs(np.linalg.eigvals(A))
    f_lin = np.sort(w[w > 1.0])[0] / (2 * np.pi)     # hub-free (pinned) first mode
    assert f_meas == pytest.approx(f_lin, rel=0.01)


def test_pzt_input_bends_the_strip_and_is_clipped():
    p = build_plant('piezo_link')
    p.step(0.001, np.zeros(1), np.array([1000.0]))
    assert p.applied_voltage()[0] == 150.0
    lin = p.linearize()
    assert abs(lin.B[1, 1]) > 0 and lin.B[0, 1] == 0.0


def test_torque_is_clipped_and_reported():
    p = build_plant('piezo_link')
    p.step(0.001, np.array([1e3]))
    assert p.applied_torque()[0] == pytest.approx(34.0)
    p.step(0.001, np.array([-1e3]))
    assert p.applied_torque()[0] == pytest.approx(-34.0)


@pytest.mark.parametrize('torque,volt', [([np.nan], None), ([np.inf], None), ([1.0, 2.0], None),
                                         ([0.0], [np.nan])])
def test_non_finite_or_missized_inputs_raise_and_leave_state(torque, volt):
    p = build_plant('piezo_link')
    p.step(0.001, np.array([1.0]))
    before = p.state()
    with pytest.raises(PlantInputError):
        p.step(0.001, np.array(torque), None if volt is None else np.array(volt))
    np.testing.assert_array_equal(p.state(), before)


def test_wrench_on_unknown_link_raises():
    p = build_plant('piezo_link')
    with pytest.raises(PlantInputError, match='unknown link'):
        p.step(0.001, np.zeros(1), None, [Wrench('nope', np.zeros(3), np.zeros(3))])


def test_hub_wrench_equals_joint_torque():
    a, b = build_plant('piezo_link'), build_plant('piezo_link')
    for _ in range(100):
        a.step(0.001, np.array([0.3]))
        b.step(0.001, np.zeros(1), None, [Wrench('hub', np.zeros(3), np.array([0, 0, 0.3]))])
    np.testing.assert_allclose(a.state(), b.state(), atol=1e-12)


def test_tip_acceleration_is_zero_without_accelerometer():
    p = build_plant('piezo_link')
    assert p.accel_frame == '' and p.accel_channels == ()
    np.testing.assert_array_equal(p.tip_acceleration(), np.zeros(3))


def test_polyline_exaggerates_deflection():
    p = build_plant('piezo_link')
    p.set_elastic_state([0.01, 0.0, 0.0])
    a = p.arm_polylines(1.0)[0]
    b = p.arm_polylines(10.0)[0]
    assert a.shape[1] == 3
    assert b[-1, 1] == pytest.approx(10 * a[-1, 1])
    assert a[-1, 0] == pytest.approx(L, rel=1e-6)


def test_quintic_design_point():
    r = quintic_residual(build_plant('piezo_link').linearize())
    print('quintic 0->pi/2 in 0.5 s:', r)
    assert 170 < r.residual_peak < 210
    assert r.one_second_after > 100                  # still saturates the converter
    assert 8.5 < r.settling_after_stop < 10.5


def test_gauge_sensor_is_seeded_saturating_and_quantised():
    p = build_plant('piezo_link')
    true = np.array([[0.0], [50.0], [250.0], [-250.0]])

    def run(seed):
        bank = SensorBank(p.gauge_channels, np.random.default_rng(seed))
        return np.array([bank.measure(t) for t in true])

    a, b, c = run(3), run(3), run(4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)
    assert a[2, 0] == 100.0 and a[3, 0] == -100.0
    q = p.gauge_channels[0].quantization
    np.testing.assert_allclose(a[:2] / q, np.round(a[:2] / q), atol=1e-6)


@pytest.mark.parametrize('path,value,field', [
    (('link', 'length'), -1.0, 'link.length'),
    (('link', 'n_modes'), 0, 'link.n_modes'),
    (('link', 'damping_ratio'), 'lots', 'link.damping_ratio'),
    (('pzt', 0, 'start'), 0.7, 'pzt[0].start'),
    (('gauges', 0, 'position'), 2.0, 'gauges[0].position'),
    (('actuator', 'torque_limit'), 0.0, 'actuator.torque_limit'),
    (('gauges', 0, 'saturation'), -5.0, 'gauges[0].saturation'),
])
def test_malformed_robot_file_names_the_field(tmp_path, path, value, field):
    d = shipped()
    node = d
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    f = tmp_path / 'bad_link.yaml'
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(ConfigError) as err:
        build_plant(str(f))
    msg = str(err.value)
    assert 'bad_link.yaml' in msg and field in msg and repr(value) in msg


def test_missing_section_is_named(tmp_path):
    d = shipped()
    del d['actuator']
    f = tmp_path / 'bad.yaml'
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(ConfigError, match='actuator'):
        build_plant(str(f))


def test_ritz_with_patch_structure_matches_fine_stepped_fem():
    """The Ritz step itself: patches on (mass + stiffness) vs a fine FEM of the stepped strip."""
    import scipy.linalg as sl

    from flexarm_nodes.models import fem
    d = shipped()
    d['pzt'][0]['structure'] = True
    d['link']['tip_mass'] = 0.02
    p = assumed_modes_plant.build(Fields(d, '', 'test.yaml'), None, 0)
    pz = p.modal_model.link.pzts[0]
    sections = [fem.Section(10, 0.01, EI, RHOA),
                fem.Section(40, 0.05, EI + pz.added_ei(T), RHOA + pz.added_rho_a()),
                fem.Section(120, L - 0.06, EI, RHOA)]
    M, K = fem.assemble(fem.mesh(sections), tip_mass=0.02)
    f_fem = np.sqrt(sl.eigh(K[1:, 1:], M[1:, 1:], eigvals_only=True)[:3]) / (2 * np.pi)
    f = p.natural_frequencies()
    print('Ritz (patch structure on) vs stepped FEM [Hz]', f, f_fem)
    np.testing.assert_allclose(f, f_fem, rtol=0.01)


def test_step_n_equals_repeated_steps():
    """Equal to n calls of step (a wrench's direction is taken once per call: ~1e-7)."""
    a, b = build_plant('piezo_link'), build_plant('piezo_link')
    w = [Wrench('link', np.array([0.0, 0.5, 0.0]), np.zeros(3))]
    for k in range(50):
        tau, v = np.array([0.3 * np.sin(k)]), np.array([20.0 * np.cos(k)])
        wr = w if 10 <= k < 15 else ()
        a.step_n(0.0005, 4, tau, v, wr)
        for _ in range(4):
            b.step(0.0005, tau, v, wr)
        np.testing.assert_allclose(a.strain(), b.strain(), rtol=1e-9 if k < 10 else 1e-6,
                                   atol=1e-9)
    np.testing.assert_allclose(a.state(), b.state(), rtol=1e-6, atol=1e-9)
    assert a.t == pytest.approx(b.t)


def test_gauge_offset_and_gain_come_from_the_robot_file(tmp_path):
    d = shipped()
    d['gauges'][0].update(offset=2.5, gain=2.0, noise_std=0.0, quantization=0.0)
    f = tmp_path / 'offset_link.yaml'
    f.write_text(yaml.safe_dump(d))
    p = build_plant(str(f))
    bank = SensorBank(p.gauge_channels, np.random.default_rng(0))
    np.testing.assert_allclose(bank.measure(np.array([10.0])), [22.5])
    np.testing.assert_allclose(bank.measure(np.array([60.0])), [100.0])   # saturates


def test_structure_flag_must_be_boolean(tmp_path):
    d = shipped()
    d['pzt'][0]['structure'] = 'yes'
    f = tmp_path / 'flag_link.yaml'
    f.write_text(yaml.safe_dump(d))
    with pytest.raises(ConfigError, match=r'pzt\[0\]\.structure'):
        build_plant(str(f))


def test_voltage_on_a_robot_without_pzt_is_rejected():
    p = uniform()
    with pytest.raises(PlantInputError, match='no PZT'):
        p.step(0.001, np.zeros(1), np.array([1.0]))
    p.step(0.001, np.zeros(1), np.zeros(0))


@pytest.mark.parametrize('structure', [False, True])
def test_shipped_piezo_link_matches_the_stepped_closed_form(structure):
    d = shipped()
    d['pzt'][0]['structure'] = structure
    p = assumed_modes_plant.build(Fields(d, '', 'test.yaml'), None, 0)
    f, closed = p.natural_frequencies(), p.closed_form_frequencies()
    print(f'piezo_link (structure {structure}) vs stepped closed form [Hz]', f, closed)
    np.testing.assert_allclose(f, closed, rtol=0.01)
