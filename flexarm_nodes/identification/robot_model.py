"""What identification takes from a robot file: the rigid-link pinocchio model (its
kinematics; its inertias are the truth a simulation identifies against), rotor inertias,
friction and its thresholds. Only joint-elastic robots (``model: elastic_joint``, e.g.
ind6) have the rigid links, rotors and eq. 3 friction this needs."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from flexarm_nodes.identification.errors import IdentificationError
from flexarm_nodes.identification.regressor import FrictionThresholds, true_parameters
from flexarm_nodes.models.elastic_joint_plant import ElasticJointPlant


@dataclass(frozen=True)
class RobotTruth:
    """The plant's rigid model: pinocchio model, rotor inertias B [kg·m²], the eq. 3
    friction (models.elastic_joint_friction.PiecewiseFriction) and its thresholds."""

    model: object
    rotor: np.ndarray
    friction: object
    thresholds: FrictionThresholds

    def parameters(self, friction: bool = True) -> np.ndarray:
        """The full true δ (regressor.true_parameters)."""
        return true_parameters(self.model, self.rotor, self.friction if friction else None)


def robot_truth(plant) -> RobotTruth:
    """RobotTruth of a built plant; IdentificationError for a plant without rigid links."""
    if not isinstance(plant, ElasticJointPlant):
        raise IdentificationError(f'robot {plant.name!r}: identify-dynamics needs a '
                                  'rigid-link robot with rotors (model: elastic_joint, e.g. '
                                  'ind6)')
    dyn = plant.dyn
    f = dyn.friction
    return RobotTruth(dyn.model, np.asarray(dyn.B, dtype=float), f,
                      FrictionThresholds(np.asarray(f.stick_speed, dtype=float),
                                         np.asarray(f.regime2_speed, dtype=float)))
