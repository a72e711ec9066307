"""(a) piezo_link over DDS in lockstep: plant_sim + velocity_controller + vibration_damping in
separate processes. After an initial deflection the root strain settles to 1 µε ([OptPZT]'s
0.1 V threshold, docs/architecture.md, Robots) faster with pzt_velocity than with off."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_nodes.control.closed_loop import settling_time

from .conftest import wait_for_plant

pytestmark = pytest.mark.ros

SIM_S = 5.0


def run(procs, probe, law: str, tag: str) -> tuple[np.ndarray, np.ndarray]:
    procs.start_node(f'plant_{tag}', 'plant_sim', params={
        'robot': 'piezo_link', 'clock_mode': 'lockstep', 'initial_elastic': [8e-4, 0.0, 0.0],
        'lockstep_inputs': ['motor_effort', 'pzt_voltage'], 'marker_rate': 0.0,
        'stop_after': SIM_S})
    wait_for_plant(probe)
    procs.start_node(f'vc_{tag}', 'velocity_controller', params={
        'robot': 'piezo_link', 'bandwidth_hz': 10.0, 'lockstep': True,
        'wait_for_damping': True})
    procs.start_node(f'vd_{tag}', 'vibration_damping', params={
        'robot': 'piezo_link', 'law': law, 'pzt_gains': [-0.02]})

    def sim_t():
        s = probe.msgs['strain']
        return cv.stamp_to_ns(s[-1].header.stamp) / 1e9 if s else -1.0

    assert probe.spin_until(lambda: sim_t() >= SIM_S - 0.01, 60), \
        f'{law}: lockstep run stalled at t = {sim_t():.3f} s'
    by_stamp = {cv.stamp_to_ns(m.header.stamp): m.position[0] for m in probe.msgs['strain']}
    t = np.array(sorted(by_stamp)) / 1e9
    x = np.array([by_stamp[k] for k in sorted(by_stamp)])
    procs.stop()
    procs.children.clear()
    for msgs in probe.msgs.values():
        msgs.clear()
    return t, x


def test_pzt_velocity_settles_to_1_microstrain_faster_than_off(procs, probe):
    t_off, x_off = run(procs, probe, 'off', 'off')
    t_pzt, x_pzt = run(procs, probe, 'pzt_velocity', 'pzt')
    for t, x in ((t_off, x_off), (t_pzt, x_pzt)):
        assert t[0] == 0.0 and np.all(np.diff(t) > 0) and len(t) > 0.95 * t[-1] / 0.002
        assert abs(x[0]) > 20.0                        # the initial deflection is seen
    s_off = settling_time(t_off, x_off, 1.0)
    s_pzt = settling_time(t_pzt, x_pzt, 1.0)
    print(f'settling to 1 µε: off {s_off:.2f} s, pzt_velocity {s_pzt:.2f} s')
    assert s_pzt < 0.7 * min(s_off, SIM_S)


@pytest.mark.parametrize('gated', [True, False])
def test_freerun_waits_for_the_pzt_feedback(procs, probe, gated):
    """(b) The same deflection in freerun: the plant runs as fast as its loops answer. Gated,
    it integrates [t_k, t_k+1) only once pzt_voltage(t_k) is there, so the L-type feedback
    acts without delay and the strain settles as in lockstep; ungated, the plant runs ahead
    of the damping node and the late voltage does not damp (one sample of delay already
    turns this law into excitation: docs/safety.md, The PZT stream gate)."""
    procs.start_node('vc', 'velocity_controller', params={
        'robot': 'piezo_link', 'bandwidth_hz': 10.0})
    procs.start_node('vd', 'vibration_damping', params={
        'robot': 'piezo_link', 'law': 'pzt_velocity', 'pzt_gains': [-0.02]})
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'piezo_link', 'clock_mode': 'freerun', 'initial_elastic': [8e-4, 0.0, 0.0],
        'command_timeout': 0.5, 'wait_for_commands': True, 'wait_for_subscribers': 2,
        'gate_commands': gated, 'marker_rate': 0.0, 'status_period': 0.1,
        'stop_after': SIM_S})

    def sim_t():
        s = probe.msgs['strain']
        return cv.stamp_to_ns(s[-1].header.stamp) / 1e9 if s else -1.0

    assert probe.spin_until(lambda: sim_t() >= SIM_S - 0.01, 120), \
        f'freerun run stalled at t = {sim_t():.3f} s'
    by_stamp = {cv.stamp_to_ns(m.header.stamp): m.position[0] for m in probe.msgs['strain']}
    t = np.array(sorted(by_stamp)) / 1e9
    x = np.array([by_stamp[k] for k in sorted(by_stamp)])
    late = np.abs(x[t > SIM_S - 1.0]).max()
    settle = settling_time(t, x, 1.0)
    print(f'freerun gated={gated}: settling to 1 µε {settle:.2f} s, |strain| in the last '
          f'second {late:.1f} µε')
    if gated:
        assert settle < 3.0 and late < 1.0
    else:
        assert late > 1.0
