"""Robot dictionaries for the finite-segment tests (a cantilever, tudora3 variants)."""
from __future__ import annotations

import copy

import yaml

from flexarm_nodes.models.finite_segment_plant import FiniteSegmentPlant, build
from flexarm_nodes.models.spec import Fields
from flexarm_nodes.paths import robot_file
from flexarm_studies.finite_segment_study import cantilever_robot

# aluminium strip 500 × 40 × 3 mm
LENGTH, WIDTH, THICK, E, RHO = 0.5, 0.04, 0.003, 7.0e10, 2700.0
EI = E * WIDTH * THICK ** 3 / 12.0
RHO_A = RHO * WIDTH * THICK


def cantilever_dict(segments: int, tip_mass: float = 0.0, tip_inertia: float = 0.0,
                    damping_ratio: float = 0.0, bending_axis=(0.0, 0.0, 1.0)) -> dict:
    """One hub joint (axis z) carrying one elastic link along x; no gravity."""
    return cantilever_robot(segments, LENGTH, WIDTH, THICK, E, RHO, tip_mass, tip_inertia,
                            damping_ratio, bending_axis)


def tudora3_dict() -> dict:
    return yaml.safe_load(robot_file('tudora3').read_text())


def undamped(d: dict) -> dict:
    d = copy.deepcopy(d)
    for j in d['joints']:
        if j['link']['type'] == 'elastic':
            j['link']['elastic']['damping_ratio'] = 0.0
    return d


def without_limits(d: dict) -> dict:
    """The robot without hard stops and torque–speed lines (torque limits only)."""
    d = copy.deepcopy(d)
    for j in d['joints']:
        j.pop('stops', None)
        j['actuator'].pop('no_load_speed', None)
    return d


def plant_from(d: dict, source: str = 'test.yaml') -> FiniteSegmentPlant:
    return build(Fields(d, '', source), None)
