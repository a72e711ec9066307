"""The strain feedback's gain schedule, in-process (docs/safety.md, "The strain-feedback limit
cycle"): tudora3 held still at several poses with [EAMPC] Table 1's gains, a 5 N pulse on the
forearm at 0.2 s; plane 1's (gauge 1) largest strain 2–3 s after the pulse with the law off,
with the fixed gains and with the scheduled gains, and the model's coupling S_11(q)/S_11(0).

    .venv/bin/python bench/strain_schedule.py

Last line: ``fixed_rang=<poses where the fixed gains end above 10x law off> scheduled_damped=<poses
where the scheduled gains end below law off> poses=<n>``.
"""
from __future__ import annotations

import numpy as np

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.control.cascade import LawSettings
from flexarm_nodes.control.closed_loop import RunSpec, run_closed_loop
from flexarm_nodes.models.registry import build_plant

GAINS = (0.0022, 0, 0, 0, 0, -0.0075)   # [EAMPC] Table 1: k_11, k_32
POSES = ((1.47, -0.8, -1.21), (1.47, -1.4, -1.21), (1.47, -1.7, -1.21),
         (1.47, -2.12, -1.21), (0.0, -2.5, 1.0))


def late_strain(plant, q, law: str, schedule: bool) -> float:
    spec = RunSpec(duration=3.0, q0=q, reference=lambda t: np.zeros(3),
                   law=LawSettings(law=law, strain_gains=GAINS if law != 'off' else (),
                                   strain_gain_schedule=schedule),
                   pulses=((0.2, Wrench('forearm', np.array([0.0, 5.0, 5.0]), np.zeros(3))),))
    r = run_closed_loop(plant, spec)
    return float(np.abs(r.strain[r.t > 2.0, 0]).max())


def main() -> int:
    plant = build_plant('tudora3')
    s0 = plant.linearize(np.zeros(3)).strain_per_acceleration()[0, 0]
    print(f'{"q [rad]":<24} {"S11/S11(0)":>10} {"off µε":>8} {"fixed µε":>9} {"scheduled µε":>13}')
    rang = damped = 0
    for q in POSES:
        s = plant.linearize(q).strain_per_acceleration()[0, 0] / s0
        off = late_strain(plant, q, 'off', False)
        fixed = late_strain(plant, q, 'strain_feedback', False)
        sched = late_strain(plant, q, 'strain_feedback', True)
        rang += fixed > 10 * off
        damped += sched < off
        print(f'{str(list(q)):<24} {s:10.3f} {off:8.1f} {fixed:9.1f} {sched:13.1f}')
    print(f'fixed_rang={rang} scheduled_damped={damped} poses={len(POSES)}')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
