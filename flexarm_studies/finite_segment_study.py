"""Measurements on a plant by time integration: the strain response to a joint-velocity step
(the controllability experiment of [EAMPC] §4) and a segment-count study.

Joint-velocity step: the plant starts at rest at q0 (elastic links at static equilibrium);
joint j follows a velocity ramp 0 → v_step with acceleration a_ramp through a PI velocity
servo with gravity feed-forward, the other joints are held by PD + gravity feed-forward;
all servos run at every internal step. The response is the largest deviation of each gauge
from its static value, max_t |ε_g(t) − ε_g(0)| [µε].

Model-based counterpart (linearised dynamics, joints velocity-controlled): the quasi-static
strain per unit joint acceleration S = C_ε K_ee⁻¹ G with G = −M_eq (LinearModel.
joint_accel_form), which captures the downstream-inertia coupling the geometric metric
|z_j · n_i| of [EAMPC] eq. (17) ignores.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.plant import Plant
from flexarm_nodes.models.robot_facts import holding_torque


@dataclass(frozen=True)
class StepResponse:
    """Peak strain deviation per gauge [µε], and the joint-velocity tracking error [rad/s]."""

    q0: tuple[float, ...]
    peak_strain: np.ndarray
    max_velocity_error: float


def joint_velocity_step(plant: Plant, q0: Sequence[float], joint: int = 0,
                        v_step: float = 0.5, a_ramp: float = 1.0, duration: float = 3.0,
                        dt: float = 0.0005, kv: float = 300.0, ki: float = 3000.0,
                        kp_hold: float = 3000.0, kd_hold: float = 150.0) -> StepResponse:
    """Strain response to a ramped velocity step on `joint` (module docstring).

    τ_j = g_j + k_v (v_ref − v_j) + k_i ∫(v_ref − v_j) dt;  τ_other = g + k_p (q0 − q) − k_d v.
    """
    q0 = np.asarray(q0, dtype=float)
    plant.reset(q0, None, static=True)
    grav = holding_torque(plant, q0)
    eps0 = np.asarray(plant.strain(), dtype=float).copy()
    peak = np.zeros_like(eps0)
    integral, worst = 0.0, 0.0
    hold = np.ones(q0.size, dtype=bool)
    hold[joint] = False
    for k in range(int(round(duration / dt))):
        t = k * dt
        v_ref = min(v_step, a_ramp * t) if v_step >= 0 else max(v_step, -a_ramp * t)
        q, v = plant.joint_positions(), plant.joint_velocities()
        err = v_ref - v[joint]
        integral += err * dt
        worst = max(worst, abs(err)) if t > 0.2 else worst
        tau = grav + np.where(hold, kp_hold * (q0 - q) - kd_hold * v, 0.0)
        tau[joint] += kv * err + ki * integral
        plant.step(dt, tau)
        np.maximum(peak, np.abs(plant.strain() - eps0), out=peak)
    return StepResponse(tuple(q0), peak, worst)


def strain_per_joint_acceleration(lin: LinearModel) -> np.ndarray:
    """S[g, j] = quasi-static strain at gauge g per unit acceleration of joint j
    [µε/(rad/s²)]: K_ee η = G a ⇒ ε = C_ε,e K_ee⁻¹ G a."""
    _, _, K, G, _ = lin.joint_accel_form()
    return lin.C_strain[:, lin.elastic] @ np.linalg.solve(K, G)


def cantilever_robot(segments: int, length: float = 0.5, width: float = 0.04,
                     thickness: float = 0.003, modulus: float = 7.0e10,
                     density: float = 2700.0, tip_mass: float = 0.0, tip_inertia: float = 0.0,
                     damping_ratio: float = 0.0,
                     bending_axis: Sequence[float] = (0.0, 0.0, 1.0)) -> dict:
    """Robot-file mapping of one hub joint (axis z) carrying one elastic link along x, no
    gravity, a root gauge 'root' (for convergence studies against beam.py)."""
    return {'name': 'cantilever', 'model': 'finite_segment', 'gravity': [0.0, 0.0, 0.0],
            'joints': [{
                'name': 'hub', 'axis': [0.0, 0.0, 1.0],
                'limits': {'position': [-3.0, 3.0], 'velocity': 1.0},
                'actuator': {'torque_limit': 10.0},
                'link': {'name': 'beam', 'type': 'elastic',
                         'elastic': {'length': length, 'bending_axis': list(bending_axis),
                                     'material': {'modulus': modulus, 'density': density},
                                     'section': {'width': width, 'thickness': thickness},
                                     'segments': segments, 'damping_ratio': damping_ratio},
                         'tip': {'mass': tip_mass,
                                 'inertia': [tip_inertia] * 3 + [0.0, 0.0, 0.0]}}}],
            'sensors': {'strain_gauges': [{'name': 'root', 'link': 'beam'}]}}
