"""Build a plant from a robot file: the file's ``model`` field picks the builder."""
from __future__ import annotations

import importlib

from flexarm_nodes.models.plant import Plant, check_plant
from flexarm_nodes.models.spec import load_robot_fields

# model key -> module providing `build(fields, path, seed) -> Plant`
_BUILDERS = (
    ('assumed_modes', 'flexarm_nodes.models.assumed_modes_plant'),
    ('elastic_joint', 'flexarm_nodes.models.elastic_joint_plant'),
    ('fem', 'flexarm_nodes.models.fem_plant'),
    ('finite_segment', 'flexarm_nodes.models.finite_segment_plant'),
)


def model_kinds() -> tuple[str, ...]:
    """The accepted values of a robot file's ``model`` field."""
    return tuple(k for k, _ in _BUILDERS)


def build_plant(robot: str, seed: int = 0) -> Plant:
    """Plant for a shipped robot name or a robot YAML path. Raises ConfigError (bad file)
    or ModelError (a builder's plant without the robot facts of models/plant.py)."""
    fields, path = load_robot_fields(robot)
    kind = fields.text('model', choices=model_kinds())
    module = importlib.import_module(dict(_BUILDERS)[kind])
    plant = module.build(fields, path, seed)
    check_plant(plant)
    return plant
