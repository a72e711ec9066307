"""The plant interface as a package-wide convention (in the manner of python-control's
kwargs_test): (a) no module probes a plant with getattr/hasattr, nor takes the robot facts
from sim.loop; (b) every shipped robot's plant sets the robot facts and honours each
capability it declares with the declared type and shape."""
from __future__ import annotations

import ast
import re
from pathlib import Path

import numpy as np
import pytest

import flexarm_nodes
from flexarm_nodes.errors import ModelError
from flexarm_nodes.models import robot_facts
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.physical_limits import PhysicalLimits
from flexarm_nodes.models.plant import (
    REQUIRED_FACTS,
    Capability,
    CapabilityError,
    Plant,
    check_plant,
)
from flexarm_nodes.models.pose_modes import PoseModes
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.sensors import ChannelSpec
from flexarm_nodes.paths import shipped_robots

PACKAGE = Path(flexarm_nodes.__file__).parent
PROBES = ('getattr', 'hasattr')
PLANT_LIKE = re.compile(r'plant', re.IGNORECASE)
FACTS = ('gauge_channels', 'accel_channels', 'torque_limits', 'joint_inertia')


def _plant_names(tree: ast.AST) -> set[str]:
    """Local names bound to plants: assigned from a call of something named *plant*, or
    parameters annotated with a *Plant* type."""
    names: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Call) and \
                PLANT_LIKE.search(ast.unparse(node.value.func)):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.arg) and node.annotation is not None and \
                PLANT_LIKE.search(ast.unparse(node.annotation)):
            names.add(node.arg)
    return names


def plant_probes(path: Path) -> list[str]:
    """'file:line: call' for every getattr/hasattr whose object looks like a plant."""
    tree = ast.parse(path.read_text(), str(path))
    local = _plant_names(tree)
    out = []
    for node in ast.walk(tree):
        if not (isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                and node.func.id in PROBES and node.args):
            continue
        obj = node.args[0]
        src = ast.unparse(obj)
        named = {n.id for n in ast.walk(obj) if isinstance(n, ast.Name)}
        if PLANT_LIKE.search(src) or named & local:
            out.append(f'{path.relative_to(PACKAGE.parent)}:{node.lineno}: '
                       f'{ast.unparse(node)}')
    return out


def facts_from_sim_loop(path: Path) -> list[str]:
    tree = ast.parse(path.read_text(), str(path))
    return [f'{path.relative_to(PACKAGE.parent)}:{n.lineno}: from {n.module} import '
            f'{", ".join(a.name for a in n.names)}'
            for n in ast.walk(tree)
            if isinstance(n, ast.ImportFrom) and n.module == 'flexarm_nodes.sim.loop'
            and any(a.name in FACTS for a in n.names)]


def sources() -> list[Path]:
    return sorted(PACKAGE.rglob('*.py'))


def test_no_module_probes_a_plant_with_getattr():
    found = [hit for p in sources() for hit in plant_probes(p)]
    assert not found, 'plants probed instead of asked through models/plant.py:\n' + \
        '\n'.join(found)


def test_robot_facts_come_from_the_models():
    found = [hit for p in sources() for hit in facts_from_sim_loop(p)
             if not str(p).endswith('sim/loop.py')]
    assert not found, 'import robot facts from flexarm_nodes.models.robot_facts:\n' + \
        '\n'.join(found)


def test_the_probe_finder_sees_the_usual_spellings(tmp_path):
    src = tmp_path / 'flexarm_nodes' / 'probe.py'
    src.parent.mkdir()
    src.write_text(
        'def f(plant, other, q: "Plant"):\n'
        '    a = getattr(plant, "h", 1)\n'
        '    b = getattr(self.plant, "h")\n'
        '    c = hasattr(self._plant, "spec")\n'
        '    d = getattr(info.plant, "x", None)\n'
        '    e = getattr(q, "gravity_torque", None)\n'
        '    p = build_plant("x")\n'
        '    g = getattr(p, "n_report", 3)\n'
        '    ok = getattr(other, "name")\n')
    global PACKAGE
    saved, PACKAGE = PACKAGE, tmp_path / 'flexarm_nodes'
    try:
        hits = plant_probes(src)
    finally:
        PACKAGE = saved
    assert [h.split(':')[1] for h in hits] == ['2', '3', '4', '5', '6', '8']


ROBOTS = shipped_robots()


@pytest.fixture(scope='module', params=ROBOTS)
def plant(request) -> Plant:
    return build_plant(request.param)


def test_every_shipped_robot_is_tested():
    assert {'piezo_link', 'fem_link', 'tudora3', 'ind6'} <= set(ROBOTS)


def test_robot_facts_have_the_declared_types_and_shapes(plant):
    check_plant(plant)
    n = plant.n_joints
    assert np.asarray(plant.torque_limits, float).shape == (n,)
    assert np.asarray(plant.position_limits, float).shape == (n, 2)
    assert np.asarray(plant.velocity_limits, float).shape == (n,)
    assert len(plant.gauge_channels) == len(plant.gauge_names)
    assert all(isinstance(c, ChannelSpec) for c in plant.gauge_channels)
    assert len(plant.accel_channels) == (3 if plant.accel_frame else 0)
    assert isinstance(plant.internal_step, float) and plant.internal_step > 0
    assert isinstance(plant.n_report, int) and plant.n_report >= 1
    lim = plant.physical_limits
    assert isinstance(lim, PhysicalLimits) and lim.n_joints == n
    np.testing.assert_array_equal(lim.torque_limit, plant.torque_limits)
    assert isinstance(plant.capabilities, frozenset)
    assert all(isinstance(c, Capability) for c in plant.capabilities)


def test_robot_fact_functions(plant):
    n = plant.n_joints
    J = robot_facts.joint_inertia(plant)
    assert J.shape == (n,) and np.all(J > 0)
    assert robot_facts.torque_limits(plant).shape == (n,)
    assert robot_facts.position_limits(plant).shape == (n, 2)
    assert robot_facts.velocity_limits(plant).shape == (n,)
    assert len(robot_facts.gauge_channels(plant)) == len(plant.gauge_names)
    assert len(robot_facts.accel_channels(plant)) == 3
    assert robot_facts.holding_torque(plant, np.zeros(n)).shape == (n,)
    assert robot_facts.elastic_rest(plant, len(plant.elastic_names), np.zeros(n)).shape == \
        (len(plant.elastic_names),)


def _check_capability(plant: Plant, cap: Capability) -> None:
    n = plant.n_joints
    q = np.zeros(n)
    if cap is Capability.GRAVITY_TORQUE:
        g = plant.gravity_torque(q)
        assert isinstance(g, np.ndarray) and g.shape == (n,) and np.all(np.isfinite(g))
    elif cap is Capability.CLOSED_FORM_FREQUENCIES:
        f = plant.closed_form_frequencies(3)
        assert isinstance(f, np.ndarray) and f.ndim == 1 and 1 <= f.size <= 3
        assert np.all(f > 0) and np.all(np.diff(f) >= 0)
        assert isinstance(plant.closed_form_note, str) and plant.closed_form_note
    elif cap is Capability.ELASTIC_REST:
        r = plant.elastic_rest(q)
        assert isinstance(r, np.ndarray) and r.shape == (len(plant.elastic_names),)
        assert np.all(np.isfinite(r))
    elif cap is Capability.LINEAR_STATE:
        x = plant.state()
        assert isinstance(x, np.ndarray) and x.shape == (2 * plant.linearize().n,)
    elif cap is Capability.REDUCED_MODEL:
        lin, _red = plant.reduced_model()
        assert isinstance(lin, LinearModel) and lin.n_joints == n
    elif cap is Capability.STATIC_STRAIN:
        e = plant.static_strain(q)
        assert isinstance(e, np.ndarray) and e.shape == (len(plant.gauge_names),)
        # the strain the plant starts with at rest there (static equilibrium)
        plant.reset(q)
        assert np.allclose(e, plant.strain(), atol=1e-9)
    elif cap is Capability.POSE_FREQUENCIES:
        poses = plant.pose_frequencies()
        assert isinstance(poses, tuple) and poses
        assert sum(p.test for p in poses) <= 1
        for p in poses:
            assert isinstance(p, PoseModes) and p.q.shape == (n,)
            for hz in (p.locked, p.free, p.single_locked, p.single_free):
                assert isinstance(hz, np.ndarray) and hz.ndim == 1 and np.all(hz > 0)
            assert np.all(np.diff(p.locked) >= 0) and np.all(np.diff(p.free) >= 0)
    else:      # a new Capability needs its check here
        raise AssertionError(f'no interface check for {cap}')


@pytest.mark.parametrize('cap', list(Capability))
def test_declared_capabilities_return_the_declared_type_and_shape(plant, cap):
    if cap in plant.capabilities:
        _check_capability(plant, cap)
    else:
        with pytest.raises(CapabilityError, match=f'{plant.name}: this plant does not offer '
                                                  f'{cap.value}'):
            getattr(plant, cap.value)()  # the method name the Enum declares, not a probe


def test_declaring_a_capability_without_its_method_fails_at_class_creation():
    with pytest.raises(TypeError, match='declares GRAVITY_TORQUE but does not define'):
        class Bad(Plant):     # noqa: F841
            capabilities = frozenset({Capability.GRAVITY_TORQUE})


def test_check_plant_names_the_missing_or_bad_fact():
    p = build_plant('piezo_link')
    p.velocity_limits = np.array([0.0])
    with pytest.raises(ModelError, match=r'piezo_link: plant fact velocity_limits = '
                                         r'\[0.0\]: expected values > 0') as err:
        check_plant(p)
    assert '\n' not in str(err.value)
    p = build_plant('piezo_link')
    del p.internal_step
    with pytest.raises(ModelError, match='does not set a required robot fact'):
        check_plant(p)
    assert set(REQUIRED_FACTS) >= {'torque_limits', 'internal_step'}


def test_physical_limits_default_to_the_torque_limits_and_may_be_assigned():
    from ...support.reference_plant import LinearModelPlant, hub_beam_model

    p = LinearModelPlant(hub_beam_model(), torque_limit=5.0)
    lim = p.physical_limits
    assert lim.torque_limit.tolist() == p.torque_limits.tolist() and not lim.has_stops
    new = PhysicalLimits.build(p.n_joints, torque_limit=p.torque_limits, no_load_speed=3.0)
    p.physical_limits = new      # how a plant that stores its limits sets them
    assert p.physical_limits is new
    with pytest.raises(TypeError, match='expected a PhysicalLimits'):
        p.physical_limits = 5.0
