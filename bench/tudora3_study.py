"""tudora3 / finite-segment figures for docs/tudora.md: segment-count study against the
Euler–Bernoulli closed forms, natural frequencies at several configurations, the joint-1
controllability experiment (simulated and model-based), energy drift and in-process speed.

    .venv/bin/python bench/tudora3_study.py [--quick]

Last line: ``tudora3_rtf=<cpu-time real-time factor with 500 Hz readout> ...``.
"""
from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

import numpy as np

from flexarm_nodes.models import beam
from flexarm_nodes.models.finite_segment_plant import build
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.spec import Fields, load_robot_fields
from flexarm_studies.finite_segment_study import (
    cantilever_robot,
    joint_velocity_step,
    strain_per_joint_acceleration,
)

CONFIGS = (('straight, horizontal', (0.0, 0.0, 0.0)),
           ('straight, q2 = -π/4', (0.0, -math.pi / 4, 0.0)),
           ('straight, vertical', (0.0, -math.pi / 2, 0.0)),
           ('Table 2 #1/#4 end: elbow π/2', (0.0, 0.0, math.pi / 2)),
           ('Table 2 #2: q2 -π/4, elbow π/2', (0.0, -math.pi / 4, math.pi / 2)),
           ('Table 2 #3: q2 -π/2, elbow π/2', (0.0, -math.pi / 2, math.pi / 2)))


def segment_study() -> None:
    L, w, t, E, rho = 0.5, 0.04, 0.003, 7.0e10, 2700.0
    EI, rhoA = E * w * t ** 3 / 12, rho * w * t
    print('## segment-count study: cantilever 500 x 40 x 3 mm aluminium, error [%] vs '
          'Euler-Bernoulli (beam.py)')
    print('| n | f1 bare | f2 bare | f3 bare | f1 0.3 kg tip | f2 0.3 kg tip | '
          'static tip deflection |')
    print('|---|---|---|---|---|---|---|')
    ref0 = beam.natural_frequencies(3, L, EI, rhoA)
    ref1 = beam.natural_frequencies(3, L, EI, rhoA, 0.3)
    for n in (1, 2, 3, 4, 5, 6, 8, 10, 20):
        f0 = build(Fields(cantilever_robot(n), '', 'c.yaml'), None).natural_frequencies()
        f1 = build(Fields(cantilever_robot(n, tip_mass=0.3), '', 'c.yaml'),
                   None).natural_frequencies()
        cells = []
        for f, ref, i in ((f0, ref0, 0), (f0, ref0, 1), (f0, ref0, 2), (f1, ref1, 0),
                          (f1, ref1, 1)):
            cells.append(f'{100 * (f[i] - ref[i]) / ref[i]:+.2f}' if i < f.size else '—')
        static = -100 / (4 * n * n)
        print(f'| {n} | ' + ' | '.join(cells) + f' | {static:+.2f} |')
    print(f'reference: bare {np.round(ref0, 3)} Hz, tip mass {np.round(ref1, 3)} Hz; '
          'static deflection of the RFE layout PL³/3EI·(1 − 1/(4n²))')


def clamped_damping(lin, n: int = 2) -> np.ndarray:
    """Damping ratios of the n slowest clamped modes: eigenvalues of the elastic block."""
    e = lin.elastic
    k = e.stop - e.start
    A = np.block([[np.zeros((k, k)), np.eye(k)],
                  [-np.linalg.solve(lin.M[e, e], lin.K[e, e]),
                   -np.linalg.solve(lin.M[e, e], lin.D[e, e])]])
    lam = np.linalg.eigvals(A)
    lam = lam[lam.imag > 0]
    lam = lam[np.argsort(np.abs(lam))][:n]
    return -lam.real / np.abs(lam)


def frequencies(plant) -> None:
    print('\n## tudora3 clamped natural frequencies (joints fixed, linearised at static '
          'equilibrium)')
    print('| configuration q [rad] | plane 1 (upper arm) | plane 2 (forearm) | modes 1-4 [Hz] '
          '| ζ modes 1, 2 |')
    print('|---|---|---|---|---|')
    for label, q in CONFIGS:
        planes = {plant._arm.elastic_links[li].name: w / (2 * math.pi)
                  for w, li in plant._plane_modes(np.asarray(q))}
        lin = plant.linearize(q)
        f = lin.clamped_modes()[0][:4]
        z = clamped_damping(lin)
        print(f'| {label} ({", ".join(f"{v:+.3f}" for v in q)}) | {planes["upper_arm"]:.3f} | '
              f'{planes["forearm"]:.3f} | {", ".join(f"{v:.2f}" for v in f)} | '
              f'{z[0]:.4f}, {z[1]:.4f} |')
    print(f'stiffest segment mode at the damping reference: {plant.max_mode_frequency:.0f} Hz; '
          f'stiffness-proportional damping β: '
          + ', '.join(f'{k} {v:.3e} s' for k, v in plant.damping_coefficients.items()))


def controllability(plant) -> None:
    print('\n## controllability: joint-1 velocity step 0 → 0.5 rad/s at 1 rad/s² (PI servo), '
          'peak link-1 strain')
    print('| q [rad] | peak ε1 [µε] | ratio to q2 = 0 | |cos q2| | model S[1,1] '
          '[µε/(rad/s²)] | model ratio |')
    print('|---|---|---|---|---|---|')
    ref = s_ref = None
    for q in ((0.0, 0.0, 0.0), (0.0, -math.pi / 4, 0.0), (0.0, -math.pi / 2, 0.0),
              (0.0, 0.0, math.pi / 2), (0.0, -math.pi / 4, math.pi / 2),
              (0.0, -math.pi / 2, math.pi / 2)):
        pk = joint_velocity_step(plant, q).peak_strain[0]
        s = abs(strain_per_joint_acceleration(plant.linearize(q))[0, 0])
        ref = pk if ref is None else ref
        s_ref = s if s_ref is None else s_ref
        print(f'| ({", ".join(f"{v:+.3f}" for v in q)}) | {pk:.3f} | {pk / ref:.4f} | '
              f'{abs(math.cos(q[1])):.4f} | {s:.3f} | {s / s_ref:.4f} |')


def energy_drift(seconds: float) -> float:
    fields, _ = load_robot_fields('tudora3')
    for j in fields.data['joints']:
        if j['link']['type'] == 'elastic':
            j['link']['elastic']['damping_ratio'] = 0.0
    p = build(fields, None)
    q0 = [0.0, math.pi / 2, 0.3]
    p.reset(q0)
    e_static = p.energy()
    p.reset(q0, [0.4, 0.3, -0.5])
    eta, _ = p.elastic_state()
    _, phi = p.linearize(q0).clamped_modes()
    for i in (0, 1):
        eta = eta + 0.02 * phi[:, i] / np.abs(phi[:, i]).max()
    p.set_elastic_state(eta)
    e0 = p.energy()
    worst = 0.0
    for _ in range(int(seconds / 0.002)):
        p.step_n(0.0005, 4, np.zeros(3))
        worst = max(worst, abs(p.energy() - e0))
    rel = worst / (e0 - e_static)
    print(f'\n## energy drift, ζ = 0, zero torque, arm hanging and swinging, {seconds:.0f} s: '
          f'max |E − E0| = {worst:.3e} J = {100 * rel:.4f} % of the motion energy '
          f'{e0 - e_static:.4f} J')
    return rel


def _aba_baseline(plant, n: int) -> float:
    """CPU seconds per step of the cheapest explicit loop: v += h·ABA(q, v, τ − Kq − Dv),
    q += h v (not used by the plant: unstable with the joint damping at 0.5 ms)."""
    import pinocchio as pin

    m, d = plant.model, plant.model.createData()
    q, v = np.zeros(m.nv), np.zeros(m.nv)
    K, D, f, tmp = plant._K, plant._D, np.zeros(m.nv), np.zeros(m.nv)
    t0 = time.process_time()
    for _ in range(n):
        np.multiply(K, q, out=f)
        np.multiply(D, v, out=tmp)
        f += tmp
        np.negative(f, out=f)
        v += 0.0005 * pin.aba(m, d, q, v, f)
        q += 0.0005 * v
    return (time.process_time() - t0) / n


def speed(plant, repeats: int) -> tuple[float, float]:
    """CPU-time and wall-time real-time factors: 1 s of simulation at 2 kHz internal steps,
    PD hold computed and all sensors read at 500 Hz."""
    q0 = np.array([0.0, -0.5, 0.8])
    cpu, wall = [], []
    for _ in range(repeats):
        plant.reset(q0)
        grav = plant.gravity_torque(q0)
        t_cpu, t_wall = time.process_time(), time.perf_counter()
        for _ in range(500):
            tau = grav - 50.0 * (plant.joint_positions() - q0) - 5.0 * plant.joint_velocities()
            plant.step_n(0.0005, 4, tau)
            plant.strain()
            plant.tip_acceleration()
            plant.applied_torque()
        cpu.append(time.process_time() - t_cpu)
        wall.append(time.perf_counter() - t_wall)
    c, w = statistics.median(cpu), statistics.median(wall)
    plant.reset(q0)
    t0 = time.process_time()
    plant.step_n(0.0005, 4000, plant.gravity_torque(q0))
    pure = (time.process_time() - t0) / 4000
    base = _aba_baseline(plant, 4000)
    print(f'\n## speed ({repeats} repeats, median): 1 s simulated in {c * 1e3:.1f} ms CPU '
          f'({w * 1e3:.1f} ms wall) = {c / 2000 * 1e6:.1f} µs per 0.5 ms step incl. readout at '
          f'500 Hz; integrator alone {pure * 1e6:.1f} µs/step; nv = {plant.nv}; baseline '
          f'(bare symplectic Euler, one pin.aba per step, same run) {base * 1e6:.1f} µs/step '
          f'-> trapezoidal/baseline {pure / base:.2f}')
    return 1.0 / c, 1.0 / w


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--quick', action='store_true', help='shorter energy run, fewer repeats')
    ap.add_argument('--speed', action='store_true', help='only the speed figures')
    args = ap.parse_args(argv)
    plant = build_plant('tudora3')
    if args.speed:
        rtf_cpu, rtf_wall = speed(plant, 15)
        print(f'tudora3_rtf={rtf_cpu:.1f} tudora3_rtf_wall={rtf_wall:.1f}')
        return 0
    segment_study()
    frequencies(plant)
    controllability(plant)
    drift = energy_drift(2.0 if args.quick else 10.0)
    rtf_cpu, rtf_wall = speed(plant, 3 if args.quick else 7)
    print(f'tudora3_rtf={rtf_cpu:.1f} tudora3_rtf_wall={rtf_wall:.1f} '
          f'energy_drift_pct={100 * drift:.4f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
