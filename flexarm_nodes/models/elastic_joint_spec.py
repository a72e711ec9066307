"""The robot-file schema of joint-elastic arms (``model: elastic_joint``), as frozen values.

A joint-elastic robot is a serial chain of rigid links whose joints are each a motor
coupled to its link through a torsional spring–damper (the flexible-joint model). The
chain, the links, the actuators and the flange sensor use the finite-segment schema
(models/finite_segment_spec.py, docs/tudora.md; every link ``type: rigid``); each joint adds

    elasticity: {stiffness: N·m/rad, damping: N·m·s/rad}     # at the joint (link side)
    friction: {coulomb: [F_c1, F_c2], viscous: [F_v1, F_v2], stick_speed: ω_s}

(the piecewise friction of [Liang2024] eq. 3, models/elastic_joint_friction.py), and the
file adds the payload on the last link and named poses:

    payload: {mass: kg, com: [m], inertia: [kg·m², 6]}      # in the last link's frame
    poses: {name: [rad × n], ...}                          # where frequencies are reported
    test_pose: name                                        # the pose the stiffness targets

Field reference and the shipped values: docs/ind6.md. Every field is read through
:class:`~flexarm_nodes.models.spec.Fields`: a malformed file raises one ConfigError line
naming the file, the field, the value and the accepted range.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.models.elastic_joint_friction import PiecewiseFriction, meeting_speed
from flexarm_nodes.models.finite_segment_spec import ArmSpec, Inertial, _inertial, parse_arm
from flexarm_nodes.models.spec import Fields

#: refuse a friction law whose two regimes miss each other at ω_l by more than this [N·m]
FRICTION_GAP = 1e-6


@dataclass(frozen=True)
class ElasticJointSpec:
    """A whole joint-elastic robot file: the rigid chain (`arm`), per joint the spring
    stiffness K [N·m/rad] and damping D [N·m·s/rad] between motor and link (both at the
    link side of the gear), the friction law, the payload on the last link and the named
    poses [rad] (`test_pose` names the one the stiffnesses were chosen for)."""

    arm: ArmSpec
    stiffness: np.ndarray
    damping: np.ndarray
    friction: PiecewiseFriction
    payload: Inertial
    poses: dict[str, np.ndarray]
    test_pose: str

    @property
    def gear(self) -> np.ndarray:
        return np.array([j.actuator.gear for j in self.arm.joints])

    @property
    def motor_inertia(self) -> np.ndarray:
        """Rotor inertia J_m on the motor shaft [kg·m²] (robot file)."""
        return np.array([j.actuator.rotor_inertia for j in self.arm.joints])

    @property
    def reflected_inertia(self) -> np.ndarray:
        """B = N² J_m: the rotor inertia seen at the link side of the gear [kg·m²]."""
        return self.gear ** 2 * self.motor_inertia


def _friction_row(f: Fields) -> tuple[float, float, float, float, float, float]:
    """(F_c1, F_v1, F_c2, F_v2, ω_s, ω_l) of one joint's `friction` (absent: none)."""
    if f.raw('friction', None) is None:
        return 0.0, 0.0, 0.0, 0.0, 1.0, math.inf
    fr = f.sub('friction')
    c1, c2 = fr.vector('coulomb', 2, [0.0, 0.0], unit='N·m')
    v1, v2 = fr.vector('viscous', 2, [0.0, 0.0], unit='N·m·s/rad')
    for key, vals in (('coulomb', (c1, c2)), ('viscous', (v1, v2))):
        if min(vals) < 0:
            raise fr.fail(key, list(vals), 'must be >= 0 (regime 1, regime 2)')
    ws = fr.num('stick_speed', 0.01, low=0.0, low_open=True, high=1.0, unit='rad/s')
    wl = meeting_speed(c1, v1, c2, v2)
    if not (c2 == 0.0 and v2 == 0.0) and not math.isfinite(wl):
        raise fr.fail('coulomb', [c1, c2], 'regime 1 (c1 + v1 ω) and regime 2 (c2 + v2 ω) '
                      'must meet at a speed > 0 (that speed is ω_l), or give c2 = v2 = 0 '
                      'for one regime')
    if wl <= ws:
        raise fr.fail('stick_speed', ws, f'must be < the regime-2 speed {wl:g} where the '
                      f'two regimes meet [rad/s]')
    gap = abs((c1 + v1 * wl) - (c2 + v2 * wl)) if math.isfinite(wl) else 0.0
    if gap > FRICTION_GAP:
        raise fr.fail('coulomb', [c1, c2], f'regimes miss each other by {gap:g} N·m')
    return c1, v1, c2, v2, ws, wl


def parse_elastic_joint(fields: Fields) -> ElasticJointSpec:
    """The ElasticJointSpec of a ``model: elastic_joint`` file (ConfigError naming the
    field on bad input)."""
    arm = parse_arm(fields)
    if arm.gauges:
        raise fields.fail('sensors.strain_gauges', [g.channel.name for g in arm.gauges],
                          'an elastic_joint robot has rigid links (no strain gauges)')
    rows = fields.items('joints')
    k, d, fric = [], [], []
    for js, f in zip(arm.joints, rows):
        if js.link.elastic is not None:
            raise f.sub('link').fail('type', 'elastic', 'expected rigid (the elasticity of '
                                     'an elastic_joint robot is in its joints)')
        if js.stops is not None:
            raise f.fail('stops', f.raw('stops'), 'hard stops are not modelled by '
                         'elastic_joint (remove the field)')
        act = f.sub('actuator')
        if js.actuator.viscous_friction != 0.0:
            raise act.fail('viscous_friction', js.actuator.viscous_friction,
                           'must be 0 for elastic_joint (give the joint a friction field)')
        if math.isfinite(js.actuator.no_load_speed):
            raise act.fail('no_load_speed', js.actuator.no_load_speed,
                           'the torque–speed line is not modelled by elastic_joint '
                           '(remove the field)')
        if not js.actuator.rotor_inertia > 0:
            raise act.fail('rotor_inertia', js.actuator.rotor_inertia,
                           'must be > 0 for elastic_joint (the motor side has its own '
                           'dynamics) [kg·m²]')
        el = f.sub('elasticity')
        k.append(el.num('stiffness', low=0.0, low_open=True, high=1e9, unit='N·m/rad'))
        d.append(el.num('damping', 0.0, low=0.0, high=1e7, unit='N·m·s/rad'))
        fric.append(_friction_row(f))
    cols = [np.array(c, dtype=float) for c in zip(*fric)]
    payload = _inertial(fields.sub('payload')) if fields.has('payload') else Inertial.zero()
    n = len(arm.joints)
    poses: dict[str, np.ndarray] = {'zero': np.zeros(n)}
    if fields.has('poses'):
        pf = fields.sub('poses')
        for name in pf.data:
            poses[str(name)] = np.array(pf.vector(name, n, unit='rad'))
    test_pose = fields.text('test_pose', 'zero', choices=tuple(poses))
    return ElasticJointSpec(arm, np.array(k), np.array(d), PiecewiseFriction(*cols), payload,
                            poses, test_pose)
