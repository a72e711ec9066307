"""Builder for `model: assumed_modes` robot files (e.g. config/robots/piezo_link.yaml).

Reads the file through Fields (errors name file, field, value and range; schema in
docs/linear.md), assembles the Rayleigh–Ritz model of :mod:`assumed_modes` and wraps it in
the exactly discretised :class:`~flexarm_nodes.models.lti_plant.LtiSingleLinkPlant`.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from flexarm_nodes.models import lti_fields as lf
from flexarm_nodes.models.assumed_modes import (
    AssumedModeLink,
    ModalModel,
    PztPair,
    assemble,
    strain_rows,
)
from flexarm_nodes.models.lti_plant import LTI_INTERNAL_STEP, LtiSingleLinkPlant
from flexarm_nodes.models.physical_limits import PhysicalLimits
from flexarm_nodes.models.spec import Fields


def read_link(f: Fields) -> tuple[str, AssumedModeLink, lf.HubSpec]:
    """`link`, `pzt`, `joint`, `hub`, `actuator` sections → model parameters."""
    hub = lf.read_hub(f)
    lk = f.sub('link')
    name = lk.text('name', 'link')
    length = lf.positive(lk, 'length', 'm', 100.0)
    thickness = lf.positive(lk, 'thickness', 'm', 1.0)
    n_basis = lk.integer('n_basis', 12, low=1, high=40)
    n_modes = lk.integer('n_modes', low=1, high=n_basis)
    pzts = []
    for p in f.items('pzt', []):
        start = p.num('start', low=0.0, high=length, unit='m')
        plen = p.num('length', low=0.0, low_open=True, high=length - start, unit='m')
        pzts.append(PztPair(
            name=p.text('name'), start=start, length=plen,
            width=lf.positive(p, 'width', 'm', 1.0),
            thickness=lf.positive(p, 'thickness', 'm', 0.1),
            modulus=lf.positive(p, 'modulus', 'Pa', 1e13),
            density=lf.positive(p, 'density', 'kg/m³', 1e5),
            d31=p.num('d31', low=-1e-8, high=1e-8, unit='m/V'),
            voltage_limit=lf.positive(p, 'voltage_limit', 'V', 1e4),
            structure=_flag(p, 'structure', True)))
    if len({p.name for p in pzts}) != len(pzts):
        raise f.fail('pzt', [p.name for p in pzts], 'duplicate PZT names')
    link = AssumedModeLink(
        length=length, width=lf.positive(lk, 'width', 'm', 10.0), thickness=thickness,
        modulus=lf.positive(lk, 'modulus', 'Pa', 1e13),
        density=lf.positive(lk, 'density', 'kg/m³', 1e5),
        damping_ratio=lk.num('damping_ratio', low=0.0, high=1.0),
        n_basis=n_basis, n_modes=n_modes,
        hub_inertia=hub.inertia, hub_radius=hub.radius, gear_ratio=hub.gear_ratio,
        rotor_inertia=hub.rotor_inertia, joint_damping=hub.joint_damping,
        tip_mass=lk.num('tip_mass', 0.0, low=0.0, high=1e3, unit='kg'),
        tip_inertia=lk.num('tip_inertia', 0.0, low=0.0, high=1e3, unit='kg·m²'),
        pzts=tuple(pzts))
    return name, link, hub


def _flag(f: Fields, key: str, default: bool) -> bool:
    v = f.raw(key, default)
    if not isinstance(v, bool):
        raise f.fail(key, v, 'expected true or false')
    return v


def plant_from_model(robot: str, link_name: str, model: ModalModel, hub: lf.HubSpec,
                     gauges: list[lf.GaugeSpec], accel: tuple[str, tuple], gravity: float,
                     n_report: int, n_shape: int = 41,
                     limits: PhysicalLimits | None = None) -> LtiSingleLinkPlant:
    """Wrap an assembled modal model in the exactly discretised plant (limits: the hub's
    stops and torque–speed line; default: the torque limit only)."""
    p = model.link
    n = model.M.shape[0]
    L, r = p.length, p.hub_radius
    B = np.zeros((n, 1 + len(p.pzts)))
    B[0, 0] = 1.0
    for i, pz in enumerate(p.pzts):
        B[:, 1 + i] = model.pzt_input(pz)
    tip = model.shape(L)[0]
    tip_d = model.shape(L, 1)[0]
    c_acc = np.concatenate([[r + L], tip])
    j_force = c_acc.copy()
    j_torque = np.concatenate([[1.0], tip_d])
    e0 = np.zeros(n)
    e0[0] = 1.0
    xs = np.linspace(0.0, L, n_shape)
    shape = np.zeros((n_shape, n))
    shape[:, 1:] = model.shape(xs)
    nm = p.n_modes
    vmax = max((pz.voltage_limit for pz in p.pzts), default=0.0)
    return LtiSingleLinkPlant(
        name=robot, M=model.M, D=model.D, K=model.K, B=B,
        C_strain=strain_rows(model, [g.position for g in gauges]), c_acc=c_acc,
        wrench_rows={'hub': (np.zeros(n), e0), link_name: (j_force, j_torque)},
        shape_x=xs, shape=shape, hub_radius=r, tip_radius=r + L,
        torque_limit=hub.torque_limit, voltage_limit=vmax, gravity=gravity,
        elastic_names=tuple(f'{link_name}_mode{k + 1}' for k in range(nm)),
        gauge_names=tuple(g.channel.name for g in gauges),
        pzt_names=tuple(pz.name for pz in p.pzts),
        gauge_channels=tuple(g.channel for g in gauges), accel_channels=accel[1],
        n_report=n_report, joint_name=hub.joint_name, link_name=link_name,
        accel_frame=accel[0], limits=limits)


def build(fields: Fields, path: Path | None, seed: int) -> LtiSingleLinkPlant:
    """Plant for an `assumed_modes` robot file. Raises ConfigError naming the bad field."""
    robot = lf.check_name(fields)
    link_name, link, hub = read_link(fields)
    if len(link.pzts) > 1:
        raise fields.fail('pzt', [p.name for p in link.pzts], 'at most one PZT pair')
    gauges = lf.read_gauges(fields, link.length)
    accel = lf.read_accelerometer(fields)
    gravity = lf.read_gravity(fields)
    limits = lf.read_limits(fields, hub.torque_limit)
    model = assemble(link)
    lf.check_contact(fields, limits, model.M, LTI_INTERNAL_STEP)
    plant = plant_from_model(robot, link_name, model, hub, gauges, accel, gravity,
                             n_report=link.n_modes, limits=limits)
    plant.closed_form_note = 'Euler-Bernoulli characteristic equation (uniform strip)'
    plant.seed = seed
    plant.source = str(path) if path is not None else ''
    plant.modal_model = model
    plant.visual_section = (link.width, link.thickness)
    plant.segments = strip_segments(link)
    plant.tip_body = (link.tip_mass, link.tip_inertia)
    return plant


def strip_segments(link: AssumedModeLink) -> tuple[tuple[float, float, float], ...]:
    """The strip as uniform segments (length, EI, ρA), patches with their structure."""
    cuts = sorted({0.0, link.length, *(x for p in link.pzts
                                        for x in (p.start, p.start + p.length))})
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        mid = 0.5 * (a + b)
        ei, ra = link.ei, link.rho_a
        for p in link.pzts:
            if p.start <= mid <= p.start + p.length:
                ei += p.added_ei(link.thickness)
                ra += p.added_rho_a()
        out.append((b - a, ei, ra))
    return tuple(out)
