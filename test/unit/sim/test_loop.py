"""SimLoop against closed forms on an exactly integrated toy plant (see conftest.py)."""
import math

import numpy as np
import pytest

from flexarm_msgs_py.values import Wrench
from flexarm_nodes.sim.config import SimConfig
from flexarm_nodes.sim.loop import SimLoop


def test_held_torque_accelerates_a_rigid_hub_as_tau_t2_over_2j(toy):
    loop = SimLoop(toy(J=0.5), SimConfig(command_timeout=0.0))
    loop.offer_torque([], [1.0], now=0.0)
    for _ in range(500):  # 1 s
        s = loop.advance()
    assert s.stamp_ns == 1_000_000_000
    assert s.position[0] == pytest.approx(1.0 / (2 * 0.5), rel=1e-9)
    assert s.velocity[0] == pytest.approx(1.0 / 0.5, rel=1e-9)
    assert s.effort[0] == 1.0


def test_internal_steps_per_sample_and_exact_stamps(toy):
    plant = toy()
    loop = SimLoop(plant, SimConfig(internal_rate=2000.0, sensor_rate=500.0))
    for _ in range(3):
        loop.advance()
    assert plant.steps == 12 and loop.internal_steps == 12
    assert loop.t_ns == 6_000_000
    assert plant.t == pytest.approx(0.006)


def test_stale_command_brakes_to_rest_within_the_torque_limit(toy):
    J, limit, v0 = 0.5, 2.0, 10.0
    plant = toy(J=J, torque_limit=limit)
    loop = SimLoop(plant, SimConfig(command_timeout=0.1, brake_bandwidth=2.0))
    plant.reset([0.0], [v0])
    loop.offer_torque([], [0.0], now=0.0)
    v = []
    for _ in range(2500):  # 5 s
        v.append(loop.advance().velocity[0])
    assert loop.stale and loop.stale_events == 1
    taus = np.array([u[0] for u in plant.inputs])
    assert np.max(np.abs(taus)) <= limit + 1e-12
    # torque-limited phase: v = v0 - (limit/J)(t - timeout) until it nears zero
    assert v[499] == pytest.approx(v0 - limit / J * (1.0 - 0.1), abs=0.02)
    assert abs(v[-1]) < 1e-3
    assert np.all(np.diff(v[60:1100]) <= 1e-9)  # decelerates while torque-limited
    assert min(v) > -0.01 * v0  # the PI hold returns only slightly (velocity overshoot)


def test_zero_torque_behaviour_coasts(toy):
    plant = toy(J=0.5)
    loop = SimLoop(plant, SimConfig(command_timeout=0.05, stale_behavior='zero_torque'))
    plant.reset([0.0], [1.0])
    for _ in range(100):
        s = loop.advance()
    assert s.velocity[0] == pytest.approx(1.0)
    assert s.effort[0] == 0.0 and loop.stale


def test_fresh_command_releases_the_brake(toy):
    loop = SimLoop(toy(), SimConfig(command_timeout=0.1))
    loop.advance()
    assert loop.stale
    loop.offer_torque([], [0.5], now=loop.t)
    s = loop.advance()
    assert not loop.stale and s.effort[0] == 0.5


def test_nan_command_never_reaches_the_model(toy):
    plant = toy()
    loop = SimLoop(plant, SimConfig(command_timeout=0.0))
    loop.offer_torque([], [1.0], now=0.0)
    assert not loop.offer_torque([], [math.nan], now=0.0)
    assert not loop.offer_torque([], [math.inf], now=0.0)
    assert not loop.offer_torque([], [1.0, 2.0], now=0.0)
    assert not loop.offer_pzt([], [math.nan], now=0.0)
    for _ in range(10):
        s = loop.advance()
    assert loop.dropped == 4
    assert all(u[0] == 1.0 for u in plant.inputs)
    assert np.all(np.isfinite(s.position)) and s.effort[0] == 1.0


def test_pzt_voltage_is_held_and_zeroed_when_stale(toy):
    plant = toy()
    loop = SimLoop(plant, SimConfig(command_timeout=0.1))
    loop.offer_pzt([], [50.0], now=0.0)
    loop.advance(now=0.05)
    assert plant.inputs[-1][1] == 50.0
    loop.advance(now=0.2)
    assert plant.inputs[-1][1] == 0.0


def test_disturbance_pulse_gives_the_closed_form_impulse(toy):
    J, mz, dur = 0.5, 2.0, 0.05
    plant = toy(J=J)
    loop = SimLoop(plant, SimConfig(command_timeout=0.0, disturbance_duration=dur))
    loop.advance()
    loop.disturb(Wrench('link', np.zeros(3), np.array([0.0, 0.0, mz])), start=0.0031)
    for _ in range(60):
        s = loop.advance()
    assert s.velocity[0] == pytest.approx(mz * dur / J, rel=1e-9)  # J Δω = M_z Δt
    applied = [u[2] for u in plant.inputs if u[2] != 0.0]
    assert len(applied) == round(dur / loop.dt)
    assert not loop.pulses.pulses


def test_same_seed_same_noise_different_seed_different_noise(toy):
    def run(seed):
        loop = SimLoop(toy(gauge_noise=1.0), SimConfig(seed=seed))
        return [loop.advance().strain[0] for _ in range(20)]

    assert run(3) == run(3)
    assert run(3) != run(4)


def test_elastic_initial_state_rings_at_the_mode_frequency(toy):
    from flexarm_nodes.sim.free_decay import dominant_frequency

    plant = toy(fn=4.0, zeta=0.01, c=0.0)
    loop = SimLoop(plant, SimConfig(command_timeout=0.0))
    loop.reset([0.0], elastic=[0.01])
    strain = np.array([loop.advance().strain[0] for _ in range(5000)])
    assert dominant_frequency(strain, loop.period) == pytest.approx(4.0, rel=1e-3)


def test_a_diverged_model_stops_the_loop_at_the_first_non_finite_sample(toy):
    from flexarm_nodes.sim.errors import SimError

    plant = toy()
    loop = SimLoop(plant, SimConfig(command_timeout=0.0))
    plant.x[0] = math.nan
    with pytest.raises(SimError, match='non-finite'):
        loop.advance()        # the very next sample: nothing non-finite is ever published
