"""The piecewise friction of [Liang2024] eq. 3 (models/elastic_joint_friction.py): values in
each regime, odd symmetry, continuity at ω_s and ω_l, and the robot-file checks."""
import numpy as np
import pytest

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models.elastic_joint_friction import PiecewiseFriction, meeting_speed
from flexarm_nodes.models.elastic_joint_spec import parse_elastic_joint
from flexarm_nodes.models.spec import load_robot_fields

# [Liang2024] Table 3, joint 4: F_v1, F_c1, F_v2, F_c2
FV1, FC1, FV2, FC2 = 65.267, 8.969, 24.356, 33.791
WS = 0.01


def law(wl=None) -> PiecewiseFriction:
    wl = meeting_speed(FC1, FV1, FC2, FV2) if wl is None else wl
    a = np.array
    return PiecewiseFriction(a([FC1]), a([FV1]), a([FC2]), a([FV2]), a([WS]), a([wl]))


def f(w: float, fr: PiecewiseFriction | None = None) -> float:
    return float((fr or law()).torque(np.array([w]))[0])


def test_the_regimes_meet_where_the_lines_cross():
    wl = meeting_speed(FC1, FV1, FC2, FV2)
    assert wl == pytest.approx((FC2 - FC1) / (FV1 - FV2))
    assert wl == pytest.approx(0.6067, abs=1e-4)
    assert meeting_speed(32.3, 41.7, 0.0, 0.0) == np.inf      # regime 2 not identified


@pytest.mark.parametrize('w', [0.05, 0.3, 0.6])
def test_regime_1_is_coulomb_plus_viscous(w):
    assert f(w) == pytest.approx(FC1 + FV1 * w, rel=1e-12)


@pytest.mark.parametrize('w', [0.7, 1.5, 4.0])
def test_regime_2_is_coulomb_plus_viscous(w):
    assert f(w) == pytest.approx(FC2 + FV2 * w, rel=1e-12)


@pytest.mark.parametrize('w', [0.003, 0.2, 0.9, 3.0])
def test_friction_is_odd(w):
    assert f(-w) == -f(w)


def test_sticking_zone_is_the_line_through_zero_joining_regime_1():
    assert f(0.0) == 0.0
    assert f(WS / 2) == pytest.approx((FC1 + FV1 * WS) / 2, rel=1e-12)


@pytest.mark.parametrize('edge', ['stick', 'regime2'])
def test_friction_is_continuous_at_both_thresholds(edge):
    w = WS if edge == 'stick' else meeting_speed(FC1, FV1, FC2, FV2)
    eps = 1e-12      # a jump would stay; the steepest slope (~1000 N·m·s) gives 2e-9 N·m
    assert abs(f(w + eps) - f(w - eps)) < 1e-8
    assert abs(f(-w - eps) - f(-w + eps)) < 1e-8


def test_one_regime_law_uses_regime_1_at_every_speed():
    fr = PiecewiseFriction(*(np.array([x]) for x in (32.3, 41.7, 0.0, 0.0, WS, np.inf)))
    assert f(5.0, fr) == pytest.approx(32.3 + 41.7 * 5.0)


def test_max_slope_is_the_sticking_zone_slope():
    assert law().max_slope()[0] == pytest.approx((FC1 + FV1 * WS) / WS)


def _ind6_with(tmp_path, old: str, new: str) -> str:
    from flexarm_nodes.paths import robot_file

    text = robot_file('ind6').read_text()
    assert old in text
    p = tmp_path / 'bad.yaml'
    p.write_text(text.replace(old, new, 1))
    return str(p)


@pytest.mark.parametrize('old, new, match', [
    ('coulomb: [26.457, 70.107], viscous: [123.382, 51.442]',
     'coulomb: [26.457, 70.107], viscous: [23.382, 51.442]',
     r'bad.yaml: joints\[0\].friction.coulomb = \[26.457, 70.107\]: regime 1 .* must meet'),
    ('coulomb: [26.457, 70.107]', 'coulomb: [-1.0, 70.107]',
     r'joints\[0\].friction.coulomb = \[-1.0, 70.107\]: must be >= 0'),
    ('stick_speed: 0.02}\n    link:\n      name: turret', 'stick_speed: 0.9}\n    link:\n'
     '      name: turret', r'joints\[0\].friction.stick_speed = 0.9: must be < the regime-2'),
    ('stiffness: 1.2e+5', 'stiffness: -1.0', r'joints\[0\].elasticity.stiffness = -1.0'),
    ('rotor_inertia: 3.0e-4, torque_limit: 500.0', 'rotor_inertia: 0.0, torque_limit: 500.0',
     r'joints\[0\].actuator.rotor_inertia = 0.0: must be > 0'),
    ('test_pose: test', 'test_pose: nowhere', r'test_pose = .nowhere.: expected one of'),
])
def test_bad_robot_file_gives_one_line_naming_the_field(tmp_path, old, new, match):
    fields, _ = load_robot_fields(_ind6_with(tmp_path, old, new))
    with pytest.raises(ConfigError, match=match) as err:
        parse_elastic_joint(fields)
    assert '\n' not in str(err.value)
