"""Print the measured figures of the linear single-link robots (piezo_link, fem_link).

    python -m flexarm_studies.linear_report [--robot piezo_link|fem_link] [--no-speed]

- natural frequencies measured by flexarm (hub clamped, and hub free) next to the
  Euler–Bernoulli closed form of the same (stepped) cantilever with its tip body;
- fem_link: [DelayKF] Table-3-style comparison, full 40-DOF vs IIRS 4-DOF (hub clamped) and
  41 vs 5 DOF (hub free): eigenvalues ω² [rad²/s²], frequencies [Hz], error [%];
- piezo_link: the quintic design point ([OptPZT] experiment 1);
- in-process speed: real-time factor of step_n(dt = 0.5 ms, 4) per 500 Hz sensor period
  (2 kHz internal steps) plus a sensor read (strain, joints, tip accelerometer, torque),
  after a warm-up run (median of 3).
"""
from __future__ import annotations

import argparse
import sys
import time

import numpy as np
import scipy.linalg

from flexarm_nodes.models.linear_response import quintic_residual
from flexarm_nodes.models.registry import build_plant


def pinned_frequencies(plant, n: int = 3) -> np.ndarray:
    """Hub-free elastic frequencies [Hz] (rigid mode dropped) of the full linear model."""
    w2 = scipy.linalg.eigh(plant.K, plant.M, eigvals_only=True)
    return np.sqrt(np.clip(w2[1:n + 1], 0.0, None)) / (2 * np.pi)


def iirs_table(plant) -> list[tuple[str, int, float, float, float]]:
    """Rows (case, mode, full ω², IIRS ω², error %) for the first three eigenvalues."""
    rows = []
    for clamped in (True, False):
        lin, _ = plant.reduced_model(clamped=clamped)
        if clamped:
            e = slice(1, plant.n)
            full = scipy.linalg.eigh(plant.K[e, e], plant.M[e, e], eigvals_only=True)[:3]
            red = np.sort(scipy.linalg.eigh(lin.K, lin.M, eigvals_only=True))[:3]
        else:
            full = scipy.linalg.eigh(plant.K, plant.M, eigvals_only=True)[1:4]
            red = np.sort(scipy.linalg.eigh(lin.K, lin.M, eigvals_only=True))[1:4]
        case = 'hub clamped 40 -> 4' if clamped else 'hub free 41 -> 5'
        for i in range(3):
            rows.append((case, i + 1, float(full[i]), float(red[i]),
                         100.0 * abs(red[i] / full[i] - 1.0)))
    return rows


def speed(robot: str, seconds: float = 2.0, repeats: int = 3) -> tuple[float, float]:
    """Median in-process real-time factors (wall clock, process CPU time): 2 kHz steps,
    sensor read at 500 Hz. On a shared machine the CPU-time figure is the stable one."""
    p = build_plant(robot)
    tau, volt = np.array([0.2]), np.array([5.0]) if p.pzt_names else None
    n = int(seconds / 0.002)
    rtf, cpu = [], []
    for _ in range(repeats + 1):
        p.reset()
        t0, c0 = time.perf_counter(), time.process_time()
        for k in range(n):
            tau[0] = 0.2 if (k // 50) % 2 else -0.2
            p.step_n(0.0005, 4, tau, volt)          # what plant_sim's SimLoop calls
            p.strain()
            p.joint_positions()
            p.joint_velocities()
            p.tip_acceleration()
            p.applied_torque()
        rtf.append(n * 0.002 / (time.perf_counter() - t0))
        cpu.append(n * 0.002 / max(time.process_time() - c0, 1e-9))
    return float(np.median(rtf[1:])), float(np.median(cpu[1:]))


def report_piezo(out) -> None:
    p = build_plant('piezo_link')
    link = p.modal_model.link
    f = p.natural_frequencies()
    struct = 'on' if link.pzts and link.pzts[0].structure else 'off'
    print(f'piezo_link (assumed modes, n_basis={link.n_basis}, n_modes={link.n_modes}, '
          f'PZT structure {struct})', file=out)
    closed = p.closed_form_frequencies()
    print('  hub clamped [Hz]: ' + '  '.join(f'{a:.4f}' for a in f), file=out)
    print('  closed form [Hz]: ' + '  '.join(f'{a:.4f}' for a in closed)
          + '   (Euler-Bernoulli characteristic equation of the same cantilever)', file=out)
    print('  hub free    [Hz]: ' + '  '.join(f'{a:.4f}' for a in pinned_frequencies(p)),
          file=out)
    r = quintic_residual(p.linearize())
    print(f'  quintic 0 -> pi/2 in 0.5 s (prescribed joint motion), gauge at '
          f'{1e3 * float(_gauge_position(p)):.0f} mm: peak during move {r.peak_during:.0f} ue, '
          f'residual peak {r.residual_peak:.1f} ue, max |e| 1.0-1.3 s after stop '
          f'{r.one_second_after:.0f} ue, settles to 1 ue {r.settling_after_stop:.2f} s after '
          f'the stop ({r.settling_after_stop + 0.5:.2f} s from start)', file=out)


def _gauge_position(p) -> float:
    from flexarm_nodes.models import lti_fields
    from flexarm_nodes.models.spec import load_robot_fields
    fields, _ = load_robot_fields('piezo_link')
    return lti_fields.read_gauges(fields, p.modal_model.link.length)[0].position


def report_fem(out) -> None:
    p = build_plant('fem_link')
    print(f'fem_link (FEM, {p.mesh.n_elements} elements, {p.n - 1} elastic DOF + hub; '
          f'Rayleigh alpha={p.alpha:.4g} 1/s, beta={p.beta:.4g} s)', file=out)
    f = p.natural_frequencies()
    closed = p.closed_form_frequencies()
    print('  hub clamped [Hz]: ' + '  '.join(f'{a:.4f}' for a in f), file=out)
    print('  closed form [Hz]: ' + '  '.join(f'{a:.4f}' for a in closed)
          + '   (stepped beam + payload, transfer-matrix characteristic equation)', file=out)
    print('  error       [%]:  ' + '  '.join(f'{100 * abs(a / b - 1):.1e}'
                                            for a, b in zip(f, closed)), file=out)
    print('  hub free    [Hz]: ' + '  '.join(f'{a:.4f}' for a in pinned_frequencies(p)),
          file=out)
    _, red = p.reduced_model()
    print(f'  IIRS masters {list(p.spec.masters)}, {red.iterations} iterations, converged '
          f'{red.converged} (last relative change {red.change:.1e})', file=out)
    print(f'  {"case":22s}{"mode":>5s}{"full w^2":>16s}{"IIRS w^2":>16s}'
          f'{"full Hz":>11s}{"IIRS Hz":>11s}{"error %":>11s}', file=out)
    for case, i, a, b, err in iirs_table(p):
        print(f'  {case:22s}{i:5d}{a:16.6g}{b:16.6g}{np.sqrt(a) / (2 * np.pi):11.4f}'
              f'{np.sqrt(b) / (2 * np.pi):11.4f}{err:11.2e}', file=out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog='python -m flexarm_studies.linear_report',
                                 description=__doc__.splitlines()[0])
    ap.add_argument('--robot', choices=('piezo_link', 'fem_link'), action='append')
    ap.add_argument('--no-speed', action='store_true', help='skip the timing loop')
    a = ap.parse_args(argv)
    robots = a.robot or ['piezo_link', 'fem_link']
    out = sys.stdout
    for r in robots:
        (report_piezo if r == 'piezo_link' else report_fem)(out)
    if not a.no_speed:
        figs = {r: speed(r) for r in robots}
        print('in-process real-time factor (2 kHz steps, sensors at 500 Hz, median of 3), '
              'wall clock: ' + ' '.join(f'{r}_rtf={v[0]:.0f}' for r, v in figs.items())
              + '; per CPU second: ' + ' '.join(f'{r}_rtf={v[1]:.0f}' for r, v in figs.items()),
              file=out)
    return 0


if __name__ == '__main__':
    sys.exit(main())
