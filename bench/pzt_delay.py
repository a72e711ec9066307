"""An L-type PZT feedback against delay on its voltage, in-process (docs/safety.md, "The PZT
stream gate"): piezo_link, velocity loop and `pzt_velocity` (gains [-0.02]) stepped at 500 Hz
as `control/closed_loop.py` does, with a FIFO of `d` samples on the voltage (d = 0: the voltage
computed from strain(t_k) acts on [t_k, t_k+1), as in lockstep or behind the plant's PZT gate);
a 0.1 s velocity pulse of 3 rad/s at 0.2 s; strain peak to peak 1–2 s and 4–6 s later.

    .venv/bin/python bench/pzt_delay.py

Last line: ``p2p_4_6s_um=<d0>/<d1>/...`` for the delays of DELAYS.
"""
from __future__ import annotations

import collections

import numpy as np

from flexarm_nodes.control.cascade import (
    LawSettings,
    LimitSettings,
    PiSettings,
    build_controller,
    build_law,
)
from flexarm_nodes.control.damping import DampingInput
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.models.robot_facts import joint_inertia, torque_limits
from flexarm_nodes.sim.config import SimConfig
from flexarm_nodes.sim.loop import SimLoop

DELAYS = (0, 1, 2, 3, 5, 8, 12)


def run(plant, delay: int, seconds: float = 6.0) -> np.ndarray:
    sim = SimLoop(plant, SimConfig(command_timeout=0.0, seed=0))
    sim.reset(None, None, None)
    T = sim.period
    law = build_law(LawSettings(law='pzt_velocity', pzt_gains=(-0.02,)), plant.linearize(None),
                    len(plant.gauge_names))
    ctl = build_controller(plant.joint_names, joint_inertia(plant), torque_limits(plant),
                           PiSettings(), LimitSettings())
    s = sim.sample()
    fifo = collections.deque([np.zeros(len(plant.pzt_names))] * delay)
    strain = []
    for _ in range(int(round(seconds / T))):
        t = s.t
        out = law.step(t, T, DampingInput(strain=s.strain, joints=s.position))
        ctl.set_reference(t, np.array([3.0]) if 0.2 <= t <= 0.3 else np.zeros(1))
        torque = ctl.step(t, T, s.position, s.velocity).torque
        fifo.append(out.pzt)
        sim.offer_torque(plant.joint_names, torque, t)
        sim.offer_pzt(plant.pzt_names, fifo.popleft(), t)
        strain.append(s.strain[0])
        s = sim.advance(t)
    return np.array(strain)


def main() -> int:
    plant = build_plant('piezo_link')
    late = []
    for d in DELAYS:
        x = run(plant, d)
        late.append(np.ptp(x[2000:]))
        print(f'delay {d:2d} samples: strain p2p 1-2 s {np.ptp(x[500:1000]):8.2f} µε, '
              f'4-6 s {late[-1]:8.2f} µε')
    print('p2p_4_6s_um=' + '/'.join(f'{v:.1f}' for v in late))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
