"""The composed layout (docs/safety.md, Headroom): vibration_damping and velocity_controller in
one inner_cascade process from the shipped params file, plant_sim and mpc_planner in their own.
A goal is reached within the limits; SIGKILL of the inner_cascade process mid-move takes both
controllers, and the plant brakes the arm to rest."""
import os
import signal

import pytest

from flexarm_nodes.paths import config_dir
from flexarm_nodes.runtime.launcher import node_argv
from test.integration.safety.conftest import PLANNER_SPEED, SPEED_MARGIN

pytestmark = pytest.mark.ros

GOAL = [0.0, -0.7854, 1.5708]
PARAMS = 'cascade/tudora3_strain_feedback.yaml'


def _start_cascade(arm):
    argv = node_argv('inner_cascade', params_file=str(config_dir() / PARAMS),
                     args=('--nodes', 'vibration_damping,velocity_controller'))
    return arm.procs.start('inner_cascade', argv)


def test_composed_controllers_reach_a_goal_and_their_loss_brakes_the_arm(arm):
    arm.start('plant_sim')
    cascade = _start_cascade(arm)
    arm.start('mpc_planner')
    arm.wait_samples(500)
    t0 = arm.mark()
    arm.send_goal(GOAL)
    assert arm.wait_reached(GOAL), 'the goal was not reached'
    w = arm.window(t0)
    assert w.peak_speed <= PLANNER_SPEED + SPEED_MARGIN, w.peak_text()
    arm.row('composed layout: goal reached (inner_cascade: damping + controller)', w,
            'goal reached')

    arm.send_goal([-1.5708, -0.7854, 1.5708])
    assert arm.wait_sim(lambda: abs(arm.samples[-1][3][0]) > 0.4, 20), 'no second move'
    t1 = arm.mark()
    os.kill(cascade.proc.pid, signal.SIGKILL)
    cascade.proc.wait(timeout=10)
    assert arm.wait_rest(), 'the arm did not come to rest'
    w = arm.window(t1)
    assert w.peak_speed <= PLANNER_SPEED + SPEED_MARGIN, w.peak_text()
    assert arm.alive('plant_sim') and arm.alive('mpc_planner')
    arm.row('composed layout: inner_cascade SIGKILLed mid-move (plant brakes)', w, 'at rest')
