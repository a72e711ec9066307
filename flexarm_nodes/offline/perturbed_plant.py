"""A piezo_link plant that differs from the model an optimiser plans on: the "real rig" of a
model-error study ([OptPZT] §5: the experiment against the simulation of §4).

The assumed-mode model (:mod:`flexarm_nodes.models.assumed_modes`) is, over z = [θ; η],

    M = [[J_θθ, m_θηᵀ], [m_θη, I]],  K = diag(0, ω_k²),  D = diag(c_joint, 2 ζ ω_k),

with ω_k the clamped modal frequencies. :func:`perturbed_piezo_link` rebuilds the robot file's
model with an optional tip payload (mass m_t at the tip: the Rayleigh–Ritz assembly is redone,
so every mode and the coupling m_θη move), then scales the first clamped mode's frequency by
s_f and every mode's damping ratio by s_ζ:

    ω₁' = s_f ω₁,  ζ_k' = s_ζ ζ,   i.e.  K₁₁' = s_f² K₁₁,  D₁₁' = s_ζ s_f D₁₁,  D_kk' = s_ζ D_kk,

leaving the mode shapes (strain gauge row, PZT input, coupling) as they are: a stiffer strip
or clamp than modelled, more damping than identified. With s_f = s_ζ = 1 and no payload the
matrices are the robot file's, bit for bit.

Reusable by any study that runs a plan on a plant it was not planned on (a sweep or a Monte
Carlo over the model error): the result is an ordinary
:class:`~flexarm_nodes.models.lti_plant.LtiSingleLinkPlant`.
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from flexarm_nodes.errors import ConfigError
from flexarm_nodes.models import lti_fields as lf
from flexarm_nodes.models.assumed_modes import ModalModel, assemble
from flexarm_nodes.models.assumed_modes_plant import plant_from_model, read_link, strip_segments
from flexarm_nodes.models.lti_plant import LTI_INTERNAL_STEP, LtiSingleLinkPlant
from flexarm_nodes.models.plant import check_plant
from flexarm_nodes.models.spec import load_robot_fields

#: accepted ranges of the scales and the payload
FREQ_SCALE_RANGE = (0.5, 2.0)
DAMPING_SCALE_RANGE = (0.0, 100.0)
PAYLOAD_RANGE = (0.0, 10.0)     # kg


class PlantErrorSpecError(ConfigError):
    """A model-error setting is invalid; the message names it and the accepted range."""


def _check(name: str, value: float, lo: float, hi: float, unit: str = '') -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) \
            or not math.isfinite(value) or not lo <= value <= hi:
        u = f' {unit}' if unit else ''
        raise PlantErrorSpecError(f'{name} = {value!r}: expected a value in [{lo:g}, {hi:g}]{u}')
    return float(value)


def scale_first_mode(model: ModalModel, freq_scale: float = 1.0,
                     damping_scale: float = 1.0) -> ModalModel:
    """The modal model with ω₁ → s_f ω₁ and every ζ_k → s_ζ ζ_k (module docstring).
    Raises PlantErrorSpecError for scales outside their ranges or a damping ratio s_ζ ζ ≥ 1."""
    fs = _check('freq_scale', freq_scale, *FREQ_SCALE_RANGE)
    ds = _check('damping_scale', damping_scale, *DAMPING_SCALE_RANGE)
    zeta = model.link.damping_ratio * ds
    if zeta >= 1.0:
        raise PlantErrorSpecError(f'damping_scale = {damping_scale!r}: the damping ratio '
                                  f'{model.link.damping_ratio:g} x {ds:g} = {zeta:g} must stay '
                                  '< 1 (expected damping_scale < '
                                  f'{1.0 / max(model.link.damping_ratio, 1e-12):g})')
    K, D, omega = model.K.copy(), model.D.copy(), model.omega.copy()
    if fs != 1.0:
        K[1, 1] *= fs * fs
        D[1, 1] *= fs
        omega[0] *= fs
    if ds != 1.0:
        D[1:, 1:] *= ds
    return replace(model, K=K, D=D, omega=omega)


def perturbed_piezo_link(freq_scale: float = 1.0, damping_scale: float = 1.0,
                         payload: float = 0.0, robot: str = 'piezo_link'
                         ) -> LtiSingleLinkPlant:
    """The `assumed_modes` robot (default piezo_link) with a tip payload [kg] (added to the
    file's tip mass) and its first clamped frequency scaled by `freq_scale` ∈ [0.5, 2] and
    its modal damping by `damping_scale` ∈ [0, 100] (ζ × scale < 1) (module docstring);
    payload ∈ [0, 10] kg.
    Raises PlantErrorSpecError for a bad scale or payload, ConfigError for a robot file that
    is not an assumed-mode model."""
    _check('payload', payload, *PAYLOAD_RANGE, 'kg')
    fields, path = load_robot_fields(robot)
    kind = fields.text('model')
    if kind != 'assumed_modes':
        raise PlantErrorSpecError(f'robot {robot!r} has model {kind!r}: expected an '
                                  'assumed_modes robot (piezo_link)')
    name = lf.check_name(fields)
    link_name, link, hub = read_link(fields)
    if payload:
        link = replace(link, tip_mass=link.tip_mass + float(payload))
    model = scale_first_mode(assemble(link), freq_scale, damping_scale)
    limits = lf.read_limits(fields, hub.torque_limit)
    lf.check_contact(fields, limits, model.M, LTI_INTERNAL_STEP)
    plant = plant_from_model(name, link_name, model, hub,
                             lf.read_gauges(fields, link.length), lf.read_accelerometer(fields),
                             lf.read_gravity(fields), n_report=link.n_modes, limits=limits)
    plant.closed_form_note = (f'Euler-Bernoulli characteristic equation, first mode x '
                              f'{float(freq_scale):g}, damping x {float(damping_scale):g}')
    plant.seed = 0
    plant.source = str(path) if path is not None else ''
    plant.modal_model = model
    plant.visual_section = (link.width, link.thickness)
    plant.segments = strip_segments(link)
    plant.tip_body = (link.tip_mass, link.tip_inertia)
    check_plant(plant)
    return plant


def clamped_modes(plant: LtiSingleLinkPlant) -> tuple[np.ndarray, np.ndarray]:
    """(f_k [Hz], ζ_k) of the link with the hub held still, from the eigenvalues of
    [[0, I], [−M_ηη⁻¹K_ηη, −M_ηη⁻¹D_ηη]] (λ = −ζω ± iω√(1−ζ²): ω = |λ|, ζ = −Re λ / |λ|),
    lowest first: the modes a hub-motion shaper or the [OptPZT] simulation sees."""
    n = plant.n
    Mi = np.linalg.inv(plant.M[1:, 1:])
    m = n - 1
    A = np.block([[np.zeros((m, m)), np.eye(m)],
                  [-Mi @ plant.K[1:, 1:], -Mi @ plant.D[1:, 1:]]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))]
    w = np.abs(lam)
    return w / (2 * math.pi), -lam.real / w
