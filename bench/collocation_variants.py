"""The collocation planner on the [Liang2024] line of ind6, setting by setting: what each
constraint flexarm adds to the paper's problem does, and which N a line can take.

    .venv/bin/python bench/collocation_variants.py

The line: the flange from pose p1 (P1) to P2 = (1317, 0, 294) mm at 200 mm/s with cosine
speed ramps of T_r s, sampled every 10 ms (offline/cartesian_line.py). Each row re-plans it
(planning/collocation.py, the velocity_controller's limits at the nodes) and prints IPOPT's
status, iterations and wall time, the max path deviation of eq. 21 [mm], the largest tool
tilt from the original [rad] (q2 + q3 + q5: the three pitch joints) and the peak |q̈| of joint
3 over the last 0.6 s (the stop) against the original's. "fit" is the deviation of the
rest-to-rest least-squares polynomial of degree N (the initial guess) itself.
"""
from __future__ import annotations

import numpy as np

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.offline.cartesian_line import plan_line
from flexarm_nodes.offline.trajectory_file import controller_limits
from flexarm_nodes.planning.casadi_dynamics import RigidDynamics
from flexarm_nodes.planning.chebyshev import interpolate_in_time
from flexarm_nodes.planning.collocation import (
    CollocationSettings,
    NodeLimits,
    flange_path,
    optimise,
    rest_to_rest_fit,
)

VARIANTS = (
    # (ramp [s], N, path tolerance [m] or None, orientation tolerance [rad] or None)
    (0.5, 12, None, None),
    (0.5, 12, 2e-3, None),
    (0.5, 12, 2e-3, 1e-2),
    (0.5, 12, 1e-3, 1e-2),
    (0.5, 12, 5e-4, 1e-2),
    (0.3, 12, 2e-3, 1e-2),
    (0.3, 16, 2e-3, 1e-2),
    (0.1, 12, 2e-3, 1e-2),
    (0.1, 20, 2e-3, 1e-2),
)


def _fmt(v: float | None, scale: float) -> str:
    return '–' if v is None else f'{v * scale:g}'


def main() -> None:
    p = build_plant('ind6')
    L = controller_limits(p)
    lim = NodeLimits(p.position_limits, L.velocity_max, L.acceleration_max)
    dyn = RigidDynamics(p.model, p.dyn.B)
    lines = {}
    print('| ramp [s] | N | path tol [mm] | tilt tol [mrad] | fit dev [mm] | IPOPT | iter | '
          'time [s] | max ε [mm] | max tilt [rad] | joint 3 peak q̈ at the stop [rad/s²] |')
    print('|---|---|---|---|---|---|---|---|---|---|---|')
    for ramp, n, tol, rot in VARIANTS:
        if ramp not in lines:
            lines[ramp] = plan_line(p.model, p.joint_names, 'flange_tip', p.spec.poses['p1'],
                                    [1.317, 0.0, 0.294], 0.2, ramp, 0.01)
        line = lines[ramp]
        tr = line.trajectory
        fit = interpolate_in_time(rest_to_rest_fit(tr, n), tr.times[-1], tr.times)
        fit_dev = np.max(np.linalg.norm(flange_path(p.model, 'flange_tip', fit) - line.path,
                                        axis=1))
        res = optimise(tr, dyn, p.model, lim, CollocationSettings(
            n_intervals=n, path_tolerance=tol, orientation_tolerance=rot))
        pitch = res.trajectory.positions[:, [1, 2, 4]].sum(1) - tr.positions[:, [1, 2, 4]].sum(1)
        stop = tr.times >= tr.times[-1] - 0.6
        a3 = np.max(np.abs(res.trajectory.accelerations[stop, 2]))
        a3o = np.max(np.abs(tr.accelerations[stop, 2]))
        print(f'| {ramp:g} | {n} | {_fmt(tol, 1e3)} | {_fmt(rot, 1e3)} | {fit_dev * 1e3:.2f} | '
              f'{res.status} | {res.iterations} | {res.solve_time:.2f} | '
              f'{res.max_deviation * 1e3:.2f} | {np.max(np.abs(pitch)):.3f} | '
              f'{a3:.2f} (original {a3o:.2f}) |')


if __name__ == '__main__':
    main()
