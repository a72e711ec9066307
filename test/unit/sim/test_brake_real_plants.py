"""The stale-command brake on the shipped plants: the arm comes to rest and, under gravity,
holds where it stopped; applied torque never exceeds the actuator limit."""
import numpy as np
import pytest

from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.sim.config import SimConfig
from flexarm_nodes.sim.loop import SimLoop


def test_tudora3_without_commands_holds_its_pose_against_gravity():
    q0 = np.array([0.0, -0.5, 0.5])
    loop = SimLoop(build_plant('tudora3'), SimConfig())
    loop.reset(q0)
    samples = [loop.advance() for _ in range(1500)]  # 3 s, stale from the start
    last = samples[-1]
    assert loop.stale and loop.stale_events == 1
    assert np.max(np.abs(last.velocity)) < 1e-2
    assert np.max(np.abs(last.position - q0)) < 1e-3
    lim = loop.limits
    assert all(np.all(np.abs(s.effort) <= lim + 1e-9) for s in samples)


@pytest.mark.parametrize('robot', ['piezo_link', 'fem_link'])
def test_spinning_hub_is_braked_to_rest(robot):
    plant = build_plant(robot)
    loop = SimLoop(plant, SimConfig(command_timeout=0.05))
    plant.reset([0.0], [3.0])
    v = [loop.advance().velocity[0] for _ in range(2000)]  # 4 s
    assert v[0] > 2.0
    assert max(abs(x) for x in v[-250:]) < 0.02  # at rest (the link still rings slightly)
