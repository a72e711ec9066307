"""ind6 (joint-elastic six-axis arm) over DDS: plant_sim + velocity_controller in lockstep
hold the arm still against gravity from the first step at the test pose (bumpless start,
docs/safety.md): the motors do not move, the flange IMU does not ring, and the first motor
command is already the holding torque."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant

from .conftest import run_until, series, wait_for_plant

pytestmark = pytest.mark.ros

TEST_POSE = [0.0, 1.1607, -0.5119, 0.0, 0.922, 0.0]
SIM_S = 2.0


def test_ind6_is_held_still_against_gravity_from_start(procs, probe, extra):
    extra.listen('motor_effort')
    procs.start_node('plant', 'plant_sim', params={
        'robot': 'ind6', 'clock_mode': 'lockstep', 'initial_q': TEST_POSE,
        'marker_rate': 0.0, 'stop_after': SIM_S})
    wait_for_plant(probe, keys=('joint_states', 'tip_accel'))
    procs.start_node('vc', 'velocity_controller', params={'robot': 'ind6', 'lockstep': True})
    run_until(probe, SIM_S)
    js = probe.msgs['joint_states']
    t, _ = series(js, 'position', 0)
    assert t[0] == 0.0 and len(t) > 0.95 * SIM_S / 0.002
    q = np.stack([series(js, 'position', j)[1] for j in range(6)], 1)
    drift = np.max(np.abs(q - np.array(TEST_POSE)))
    acc = np.stack([series(probe.msgs['tip_accel'], 'accel', i)[1] for i in range(3)], 1)
    noise = build_plant('ind6').accel_channels[0].noise_std          # 0.02 m/s²
    spread = float(np.max(np.std(acc, axis=0)))
    shift = float(np.max(np.abs(acc[-250:].mean(0) - acc[:250].mean(0))))
    print(f'ind6 held {SIM_S} s: max motor motion {drift:.2e} rad, IMU std {spread:.3g} '
          f'm/s² (noise {noise:g}), mean shift first/last 0.5 s {shift:.2e} m/s²')
    assert drift < 1e-4                        # nothing moves (0.1 mrad)
    assert spread < 1.2 * noise                # no ringing above the IMU's own noise
    assert shift < 0.01
    hold = build_plant('ind6').gravity_torque(TEST_POSE)
    first = min(probe.msgs['motor_effort'], key=lambda m: (m.header.stamp.sec,
                                                           m.header.stamp.nanosec))
    np.testing.assert_allclose(np.array(first.effort), hold, atol=0.5)
