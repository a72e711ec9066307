"""Builder for `model: fem` robot files (e.g. config/robots/fem_link.yaml; [DelayKF] §2).

The link is meshed from `link.sections` (Euler–Bernoulli elements, :mod:`fem`); the hub,
the tip payload (accelerometer) and the PZT pair complete the full model over
z = [θ; w_1, w'_1, …, w_ne, w'_ne]. The plant integrates the FULL model (the truth);
:meth:`FemPlant.reduced_model` gives the IIRS model onto the masters (PZT nodes and tip),
the model an estimator or controller designs with ([DelayKF] §5.1).

PZT pair between nodes p₁ < p₂ ([DelayKF] §2.2): moment M_p = E_p d31 b_p (t + t_p) V as a
pair of end moments, generalised force +M_p on w'_{p₂}, −M_p on w'_{p₁} (nothing on θ: the
pair is internal). Rayleigh damping on the elastic block, D_ee = α M_ee + β K_ee, with α, β
giving damping ratios ζ₁, ζ₂ at the first two clamped modes: ζ_i = α/(2ω_i) + β ω_i / 2.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.linalg

from flexarm_nodes.models import fem
from flexarm_nodes.models import lti_fields as lf
from flexarm_nodes.models.iirs import Reduction, iirs
from flexarm_nodes.models.linear import LinearModel
from flexarm_nodes.models.lti_plant import LTI_INTERNAL_STEP, LtiSingleLinkPlant
from flexarm_nodes.models.plant import Capability
from flexarm_nodes.models.spec import Fields

_DOFS = ('deflection', 'slope')


@dataclass(frozen=True)
class FemPzt:
    name: str
    start_node: int
    end_node: int
    width: float
    thickness: float
    modulus: float
    density: float
    d31: float
    voltage_limit: float
    structure: bool


@dataclass(frozen=True)
class FemLinkSpec:
    """Everything the FEM builder read from the file."""

    robot: str
    link_name: str
    hub: lf.HubSpec
    sections: tuple[fem.Section, ...]
    thickness: tuple[float, ...]     # per section [m]
    zeta: tuple[float, float]
    payload_mass: float
    payload_inertia: float
    pzt: FemPzt | None
    masters: tuple[tuple[int, str], ...]
    max_iterations: int
    tolerance: float
    report_modes: int


def dof_index(node: int, dof: str) -> int:
    """Index of (node, dof) among the elastic coordinates (node ≥ 1)."""
    return 2 * (node - 1) + _DOFS.index(dof)


def _flag(f: Fields, key: str, default: bool) -> bool:
    v = f.raw(key, default)
    if not isinstance(v, bool):
        raise f.fail(key, v, 'expected true or false')
    return v


def read_spec(f: Fields) -> FemLinkSpec:
    """Parse and validate a `model: fem` robot file (schema: docs/linear.md)."""
    robot = lf.check_name(f)
    hub = lf.read_hub(f)
    lk = f.sub('link')
    sections, thick = [], []
    for s in lk.items('sections'):
        t = lf.positive(s, 'thickness', 'm', 1.0)
        b = lf.positive(s, 'width', 'm', 10.0)
        e = lf.positive(s, 'modulus', 'Pa', 1e13)
        rho = lf.positive(s, 'density', 'kg/m³', 1e5)
        sections.append(fem.Section(s.integer('elements', low=1, high=200),
                                    lf.positive(s, 'length', 'm', 100.0),
                                    e * b * t ** 3 / 12.0, rho * b * t))
        thick.append(t)
    if not sections:
        raise lk.fail('sections', [], 'expected at least one section')
    ne = sum(s.n_elements for s in sections)
    dmp = lk.sub('damping')
    zeta = dmp.vector('zeta', 2)
    for i, z in enumerate(zeta):
        if not 0.0 <= z < 1.0:
            raise dmp.fail('zeta', zeta, f'entry {i} must be in [0, 1)')
    pl = lk.sub('payload', {})
    pzt = None
    items = f.items('pzt', [])
    if len(items) > 1:
        raise f.fail('pzt', [p.raw('name', '?') for p in items], 'at most one PZT pair')
    for p in items:
        a = p.integer('start_node', low=0, high=ne - 1)
        b = p.integer('end_node', low=a + 1, high=ne)
        pzt = FemPzt(p.text('name'), a, b, lf.positive(p, 'width', 'm', 1.0),
                     lf.positive(p, 'thickness', 'm', 0.1),
                     lf.positive(p, 'modulus', 'Pa', 1e13),
                     lf.positive(p, 'density', 'kg/m³', 1e5),
                     p.num('d31', low=-1e-8, high=1e-8, unit='m/V'),
                     lf.positive(p, 'voltage_limit', 'V', 1e4), _flag(p, 'structure', True))
    red = f.sub('reduction', {})
    if red.has('masters'):
        masters = []
        for m in red.items('masters'):
            masters.append((m.integer('node', low=1, high=ne), m.text('dof', choices=_DOFS)))
        if len(set(masters)) != len(masters):
            raise red.fail('masters', red.raw('masters'), 'duplicate master DOF')
    else:   # PZT end nodes (slopes, where the moments act) and the tip
        masters = [(n, 'slope') for n in ((pzt.start_node, pzt.end_node) if pzt else ())
                   if n >= 1] + [(ne, 'deflection'), (ne, 'slope')]
        masters = list(dict.fromkeys(masters))
    return FemLinkSpec(
        robot=robot, link_name=lk.text('name', 'link'), hub=hub, sections=tuple(sections),
        thickness=tuple(thick), zeta=(zeta[0], zeta[1]),
        payload_mass=pl.num('mass', 0.0, low=0.0, high=1e3, unit='kg'),
        payload_inertia=pl.num('inertia', 0.0, low=0.0, high=1e3, unit='kg·m²'),
        pzt=pzt, masters=tuple(masters),
        max_iterations=red.integer('max_iterations', 50, low=0, high=1000),
        tolerance=red.num('tolerance', 1e-12, low=0.0, low_open=True, high=1.0),
        report_modes=lk.integer('report_modes', 3, low=1, high=2 * ne))


def rayleigh(M: np.ndarray, K: np.ndarray, zeta: tuple[float, float]) -> tuple[float, float]:
    """α, β with ζ_i = α/(2ω_i) + β ω_i/2 at the first two modes of (K, M)."""
    w = np.sqrt(scipy.linalg.eigh(K, M, eigvals_only=True, subset_by_index=[0, 1]))
    A = np.array([[1 / (2 * w[0]), w[0] / 2], [1 / (2 * w[1]), w[1] / 2]])
    alpha, beta = np.linalg.solve(A, np.asarray(zeta, dtype=float))
    return float(alpha), float(beta)


class FemPlant(LtiSingleLinkPlant):
    """The full FEM link plant plus its IIRS reduction (see module docstring)."""

    capabilities = LtiSingleLinkPlant.capabilities | {Capability.REDUCED_MODEL}

    spec: FemLinkSpec
    mesh: fem.BeamMesh
    alpha: float
    beta: float

    def reduced_model(self, clamped: bool = False) -> tuple[LinearModel, Reduction]:
        """IIRS model onto [θ; masters] (clamped=False, for estimation/control) or onto the
        masters alone with the hub locked (clamped=True, [DelayKF]'s 40 → 4 comparison).
        Returns (LinearModel over the reduced coordinates, the Reduction)."""
        sp = self.spec
        idx = [1 + dof_index(n, d) for n, d in sp.masters]
        if clamped:
            e = slice(1, self.n)
            red = iirs(self.M[e, e], self.K[e, e], [i - 1 for i in idx], sp.max_iterations,
                       sp.tolerance)
            T = np.zeros((self.n, red.T.shape[1]))
            T[1:] = red.T
            nj = 0
        else:
            red = iirs(self.M, self.K, [0] + idx, sp.max_iterations, sp.tolerance)
            T = red.T
            nj = 1
        acc = np.zeros((3, T.shape[1]))
        acc[1] = self.c_acc @ T
        names = tuple(f'{d[0]}{n}' for n, d in sp.masters)
        B = T.T @ self.B
        lin = LinearModel(q=self.joint_positions(), n_joints=nj, M=red.M, D=T.T @ self.D @ T,
                          K=red.K, B=B if nj else B[:, 1:], C_strain=self.C_strain @ T,
                          C_accel_acc=acc, C_accel_disp=np.zeros_like(acc),
                          elastic_names=names, gauge_names=self.gauge_names,
                          pzt_names=self.pzt_names)
        return lin, red


def build(fields: Fields, path: Path | None, seed: int) -> FemPlant:
    """Plant for a `fem` robot file. Raises ConfigError naming the bad field."""
    sp = read_spec(fields)
    m = fem.mesh(sp.sections)
    L = m.length
    gauges = lf.read_gauges(fields, L)
    accel = lf.read_accelerometer(fields)
    gravity = lf.read_gravity(fields)
    hub = sp.hub
    ei, ra = m.ei.copy(), m.rho_a.copy()
    thick_el = np.concatenate([[t] * s.n_elements for s, t in zip(sp.sections, sp.thickness)])
    p = sp.pzt
    if p is not None and p.structure:
        el = slice(p.start_node, p.end_node)
        h = 0.5 * thick_el[el]
        ei[el] += 2.0 * p.modulus * p.width * ((h + p.thickness) ** 3 - h ** 3) / 3.0
        ra[el] += 2.0 * p.density * p.width * p.thickness
    m = fem.BeamMesh(m.x, ei, ra)
    M, K = fem.assemble(m, hub.inertia + hub.gear_ratio ** 2 * hub.rotor_inertia, hub.radius,
                        sp.payload_mass, sp.payload_inertia)
    n = M.shape[0]
    e = slice(1, n)
    alpha, beta = rayleigh(M[e, e], K[e, e], sp.zeta)
    D = np.zeros((n, n))
    D[e, e] = alpha * M[e, e] + beta * K[e, e]
    D[0, 0] = hub.joint_damping
    limits = lf.read_limits(fields, hub.torque_limit)
    lf.check_contact(fields, limits, M, LTI_INTERNAL_STEP)
    B = np.zeros((n, 1 + (p is not None)))
    B[0, 0] = 1.0
    if p is not None:
        # thickness of the strip under the patch: the element after start_node
        t_b = float(thick_el[p.start_node])
        mp = p.modulus * p.d31 * p.width * (t_b + p.thickness)
        B[1 + dof_index(p.end_node, 'slope'), 1] += mp
        if p.start_node >= 1:
            B[1 + dof_index(p.start_node, 'slope'), 1] -= mp
    C = np.zeros((len(gauges), n))
    for i, g in enumerate(gauges):
        el, _ = m.element_of(g.position)
        C[i, 1:] = 0.5 * thick_el[el] * 1e6 * m.interpolation(g.position, 2)
    r = hub.radius
    c_acc = np.zeros(n)
    c_acc[0] = r + L
    c_acc[1 + dof_index(m.n_elements, 'deflection')] = 1.0
    j_torque = np.zeros(n)
    j_torque[0] = 1.0
    j_torque[1 + dof_index(m.n_elements, 'slope')] = 1.0
    e0 = np.zeros(n)
    e0[0] = 1.0
    shape = np.zeros((m.n_elements + 1, n))      # node 0 (the clamp) stays undeflected
    for k in range(1, m.n_elements + 1):
        shape[k, 1 + dof_index(k, 'deflection')] = 1.0
    plant = FemPlant(
        name=sp.robot, M=M, D=D, K=K, B=B, C_strain=C, c_acc=c_acc,
        wrench_rows={'hub': (np.zeros(n), e0), sp.link_name: (c_acc.copy(), j_torque)},
        shape_x=m.x, shape=shape, hub_radius=r, tip_radius=r + L,
        torque_limit=hub.torque_limit, voltage_limit=p.voltage_limit if p else 0.0,
        gravity=gravity,
        elastic_names=tuple(f'{d[0]}{k}' for k in range(1, m.n_elements + 1) for d in _DOFS),
        gauge_names=tuple(g.channel.name for g in gauges),
        pzt_names=(p.name,) if p else (), gauge_channels=tuple(g.channel for g in gauges),
        accel_channels=accel[1], n_report=sp.report_modes, joint_name=hub.joint_name,
        link_name=sp.link_name, accel_frame=accel[0], limits=limits)
    plant.spec, plant.mesh, plant.alpha, plant.beta = sp, m, alpha, beta
    plant.seed = seed
    plant.source = str(path) if path is not None else ''
    segs: list[list[float]] = []
    for i in range(m.n_elements):
        le = float(m.x[i + 1] - m.x[i])
        if segs and segs[-1][1] == m.ei[i] and segs[-1][2] == m.rho_a[i]:
            segs[-1][0] += le
        else:
            segs.append([le, float(m.ei[i]), float(m.rho_a[i])])
    plant.segments = tuple(tuple(s) for s in segs)
    plant.tip_body = (sp.payload_mass, sp.payload_inertia)
    last = fields.sub('link').items('sections')[-1]
    plant.visual_section = (last.num('width'), last.num('thickness'))
    return plant
