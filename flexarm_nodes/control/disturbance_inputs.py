"""Where an external disturbance enters a single-link LTI plant (fem_link, piezo_link), for
the in-process closed loop (`closed_loop.RunSpec.excitation_input`) and the [DelayKF] studies.

Three inputs, each a generalised-force vector b over the plant's coordinates
z = [θ; elastic] (Q = b·d for a disturbance value d):

- ``joint_torque`` [N·m]: a hub torque, b = e_θ (the plant's B[:, 0]); [DelayKF] §2.1's
  external torque, the one the estimator's random-walk state stands for by default.
- ``pzt`` [V]: a disturbance in the PZT's own channel (a voltage added to the amplifier's
  output), b = B[:, 1] = M_p per volt on the slopes of the two patch nodes ([DelayKF] §2.2).
  The plant clips the sum of control and disturbance at the voltage limit.
- ``tip_force`` [N]: a force normal to the link at its tip (link-frame y), b = the tip
  deflection row c_acc ((r + L) on θ, 1 on the tip deflection): it also turns the hub.

`design_model` gives the estimator and lqr_hybrid a model whose disturbance column is b:
with the torque unknown and the joint loop off ([DelayKF]'s torque-driven hub), the joint
column of B carries only the disturbance, so replacing it by b makes the random-walk state f
and the feed-forward K_f = Γ̄⁺Γ_f ([DelayKF] eq. 37) refer to where the disturbance acts.
"""
from __future__ import annotations

from dataclasses import replace

import numpy as np

from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.lti_plant import LtiSingleLinkPlant

DISTURBANCE_INPUTS = ('joint_torque', 'pzt', 'tip_force')
DISTURBANCE_UNITS = {'joint_torque': 'N·m', 'pzt': 'V', 'tip_force': 'N'}


def disturbance_vector(plant, lm: LinearModel, where: str) -> np.ndarray:
    """b (length n = lm.M.shape[0]) for a disturbance at `where` (module docstring).
    Raises ValueError naming the input and the accepted ones, or what the plant lacks."""
    if where not in DISTURBANCE_INPUTS:
        raise ValueError(f'excitation_input = {where!r}: expected one of '
                         + ', '.join(DISTURBANCE_INPUTS))
    if lm.n_joints != 1:
        raise ValueError(f'excitation_input {where!r}: a single-joint plant is needed '
                         f'(this one has {lm.n_joints} joints)')
    if where == 'joint_torque':
        return lm.B[:, 0].copy()
    if where == 'pzt':
        if lm.B.shape[1] < 2:
            raise ValueError("excitation_input 'pzt': this robot has no PZT actuator")
        return lm.B[:, 1].copy()
    rows = plant.wrench_rows.get(plant.link_name) \
        if isinstance(plant, LtiSingleLinkPlant) else None
    if rows is None or np.size(rows[0]) != lm.M.shape[0]:
        raise ValueError("excitation_input 'tip_force': the plant gives no tip-force row "
                         'over its linear coordinates (LTI single-link plants only)')
    return np.asarray(rows[0], dtype=float).copy()


def design_model(lm: LinearModel, b: np.ndarray) -> LinearModel:
    """`lm` with its joint column of B replaced by the disturbance vector b (module
    docstring: valid when the joint torque is not a known input)."""
    b = np.asarray(b, dtype=float).reshape(-1)
    if b.shape != (lm.B.shape[0],) or not np.all(np.isfinite(b)):
        raise ValueError(f'disturbance vector of shape {b.shape}: expected '
                         f'({lm.B.shape[0]},) finite values')
    B = lm.B.copy()
    B[:, 0] = b
    return replace(lm, B=B)
