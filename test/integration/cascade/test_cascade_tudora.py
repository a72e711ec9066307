"""(b) tudora3 over DDS in lockstep with strain_feedback, arm straight (q3 = 0): the link-1
vibration decays faster at q2 = 0 than at q2 = −π/4, and at q2 = −π/2 joint 1 adds no
damping ([EAMPC]: f_11 = |cos q2|). k_11 = 0.0014 rad/s/µε is near the best free-decay gain
at q2 = 0 (`flexarm tune tudora3`, tuned on moves, gives 0.0018; above the optimum a smaller
effective gain |cos q2|·k decays faster, so the comparison needs a gain at or below it);
k_32 < 0 for tudora3's gauge-2 mounting face."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.control.closed_loop import decay_rate
from flexarm_nodes.models.registry import build_plant
from flexarm_studies.paper_runs import tudora_initial_deflection

from .conftest import reset, run_until, series, wait_for_plant

pytestmark = pytest.mark.ros

SIM_S = 2.5
GAINS = [0.0014, 0.0, 0.0, 0.0, 0.0, -0.0024]


def decay(procs, probe, q2: float, law: str) -> float:
    plant = build_plant('tudora3')
    q = [0.0, q2, 0.0]
    el = [float(v) for v in tudora_initial_deflection(plant, q)]
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'tudora3', 'clock_mode': 'lockstep', 'initial_q': q, 'initial_elastic': el,
        'marker_rate': 0.0, 'stop_after': SIM_S})
    wait_for_plant(probe)
    procs.start_node('vc', 'velocity_controller', params={
        'robot': 'tudora3', 'lockstep': True, 'wait_for_damping': True,
        'acceleration_max': [10.0]})       # as flexarm cascade (paper_runs.tudora_decay)
    procs.start_node('vd', 'vibration_damping', params={
        'robot': 'tudora3', 'law': law, 'strain_gains': GAINS})
    run_until(probe, SIM_S, key='strain')
    t, x = series(probe.msgs['strain'], 'position', 0)
    reset(procs, probe)
    assert t[0] == 0.0 and np.all(np.diff(t) > 0) and len(t) > 0.95 * t[-1] / 0.002
    return decay_rate(t, x)


def test_link1_damping_follows_cos_q2(procs, probe):
    d0 = decay(procs, probe, 0.0, 'strain_feedback')
    d45 = decay(procs, probe, -np.pi / 4, 'strain_feedback')
    d90 = decay(procs, probe, -np.pi / 2, 'strain_feedback')
    d90_off = decay(procs, probe, -np.pi / 2, 'off')
    print(f'decay 1/s: q2=0 {d0:.3f}, -pi/4 {d45:.3f}, -pi/2 {d90:.3f} (off {d90_off:.3f})')
    assert d0 > d45 > 2 * d90
    assert d90 == pytest.approx(d90_off, rel=0.1)
