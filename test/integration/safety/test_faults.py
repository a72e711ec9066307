"""Each node SIGKILLed mid-move (realtime tudora3, separate processes): the arm never exceeds
its limits and comes to rest within its deceleration limit; the other nodes keep running;
a restarted node resumes."""
import numpy as np
import pytest

from test.integration.safety.conftest import PHYSICAL_SPEED, PLANNER_SPEED, SPEED_MARGIN

pytestmark = pytest.mark.ros

GOAL = [0.0, -0.7854, 1.5708]          # joint 1 through π/2 at the planner's 0.5 rad/s
ALL = ('plant_sim', 'velocity_controller', 'vibration_damping', 'mpc_planner')
REST_WITHIN_S = 3.0     # sim s: brake (2 Hz) or μ ramp to zero, plus the links' ringing


def _moving(arm):
    arm.start(*ALL)
    arm.wait_samples(500)
    arm.send_goal(GOAL)
    assert arm.wait_sim(lambda: abs(arm.samples[-1][3][0]) > 0.4, 20), 'the move did not start'


def _others_alive(arm, killed):
    return [n for n in ALL if n != killed and not arm.alive(n)]


def test_velocity_controller_killed_mid_move_the_plant_brakes_the_arm_to_rest(arm):
    _moving(arm)
    t0 = arm.mark()
    arm.kill('velocity_controller')
    assert arm.wait_rest(), 'the arm did not come to rest'
    w = arm.window(t0)
    assert w.peak_speed <= PLANNER_SPEED + SPEED_MARGIN, w.peak_text()
    assert w.time_to_rest() < REST_WITHIN_S
    arm.watch(1.0)
    assert arm.window(arm.mark() - 1.0).displacement < 1e-3       # held, no drift
    assert not _others_alive(arm, 'velocity_controller')
    t1 = arm.mark()
    arm.start('velocity_controller')                              # takes over bumplessly
    arm.wait_samples(500)
    assert arm.window(t1).displacement < 0.01
    arm.row('velocity_controller SIGKILLed mid-move (plant brakes, restart takes over)', w)


def test_vibration_damping_killed_mid_move_the_move_finishes(arm):
    _moving(arm)
    t0 = arm.mark()
    arm.kill('vibration_damping')
    assert arm.wait_reached(GOAL, 0.02)
    w = arm.window(t0)
    k = int(np.argmax(np.max(np.abs(w.v), axis=1)))
    assert w.peak_speed <= PLANNER_SPEED + SPEED_MARGIN, \
        f'peak {np.round(w.v[k], 3)} rad/s at {w.t[k] - w.t[0]:.3f} s after the kill'
    assert not _others_alive(arm, 'vibration_damping')
    arm.row('vibration_damping SIGKILLed mid-move (move finishes)', w, 'goal reached')


def test_planner_killed_mid_move_decelerates_and_a_restarted_planner_reaches_the_goal(arm):
    _moving(arm)
    t0 = arm.mark()
    arm.kill('mpc_planner')
    assert arm.wait_rest()
    w = arm.window(t0)
    assert w.peak_speed <= PLANNER_SPEED + SPEED_MARGIN, w.peak_text()
    # μ goes stale after reference_timeout, then ramps to zero at the controller's limit
    assert w.time_to_rest() < REST_WITHIN_S
    t1 = arm.mark()
    arm.start('mpc_planner')
    arm.send_goal(GOAL)
    assert arm.wait_reached(GOAL, 0.02), 'the restarted planner did not reach the goal'
    w2 = arm.window(t1)
    assert w2.peak_speed <= PLANNER_SPEED + SPEED_MARGIN, 'after the restart: ' + w2.peak_text()
    w = arm.window(t0)
    assert not _others_alive(arm, 'mpc_planner')
    arm.row('mpc_planner SIGKILLed mid-move (μ stale → ramp to rest; restart replans)', w,
            'goal reached after restart')


def test_plant_killed_the_controllers_go_quiet_and_keep_running(arm):
    _moving(arm)
    # the observer must have heard the controller's commands before the loss (its
    # motor_effort reader can match seconds after joint_states' on a loaded machine)
    assert arm.wait(lambda: bool(arm.effort_stamps), 30), 'no motor_effort observed'
    arm.kill('plant_sim')
    arm.watch(1.5)
    last_sample = arm.samples[-1][1]
    # event-driven on joint_states: no plant, no commands (nothing spams the wire); every
    # command answers a sample the plant sent
    assert max(arm.effort_stamps) <= last_sample + 1e-9
    # and they report the loss on status
    for name in ('velocity_controller', 'vibration_damping', 'mpc_planner'):
        assert arm.wait(lambda name=name: arm.reported(name, 'no '), 10), \
            f'{name} did not report the lost plant'
    assert not _others_alive(arm, 'plant_sim')
    arm.start('plant_sim')                      # a restarted plant starts at rest, held
    arm.wait_samples(1000)
    w = arm.window(arm.mark() - 1.0)
    assert w.peak_speed < PHYSICAL_SPEED and np.isfinite(w.q).all()
    arm.row('plant_sim SIGKILLed mid-move (controllers fall silent; restarted plant)', w,
            'controllers resume')
