"""Bumpless start and hand-over: no node joining, leaving or restarting moves the arm
(realtime tudora3, separate processes, any start order)."""
import pytest

from test.integration.safety.conftest import PLANNER_SPEED, REST_SPEED, SPEED_MARGIN

pytestmark = pytest.mark.ros

STILL = 0.01     # rad: "did not move" (sensor noise and the settling of the start included)

ORDERS = {
    'all_together': [('plant_sim', 'velocity_controller', 'vibration_damping', 'mpc_planner')],
    'plant_first': [('plant_sim',), ('velocity_controller',), ('vibration_damping',),
                    ('mpc_planner',)],
    'plant_last': [('mpc_planner', 'vibration_damping', 'velocity_controller'),
                   ('plant_sim',)],
}


@pytest.mark.parametrize('order', list(ORDERS))
def test_starting_the_graph_in_any_order_leaves_the_arm_where_it_is(arm, order):
    t0 = arm.mark()
    for group in ORDERS[order]:
        arm.start(*group)
        if 'plant_sim' in group or arm.samples:
            arm.wait_samples(200)          # each joiner gets time to act before the next
    arm.watch(2.0)
    w = arm.window(t0)
    assert w.displacement < STILL, f'{order}: the arm moved {w.displacement:.4f} rad'
    assert w.peak_speed < 10 * REST_SPEED, f'{order}: peak speed {w.peak_speed:.3f} rad/s'
    arm.row(f'start order {order}: moved {w.displacement * 1e3:.1f} mrad', w, 'at rest')


def test_damping_leaving_and_joining_and_a_controller_restart_do_not_move_the_arm(arm):
    arm.start('plant_sim', 'velocity_controller', 'vibration_damping')
    arm.wait_samples(500)
    t0 = arm.mark()
    arm.kill('vibration_damping')                      # ξ stale → dropped
    arm.watch(1.0)
    arm.start('vibration_damping')                     # ξ joins again
    arm.wait_samples(500)
    arm.kill('velocity_controller')                    # plant brakes and holds
    arm.watch(1.0)
    arm.start('velocity_controller')                   # takes over from the brake
    arm.wait_samples(1000)
    w = arm.window(t0)
    assert w.displacement < STILL and w.peak_speed < 10 * REST_SPEED, \
        f'moved {w.displacement:.4f} rad, peak {w.peak_speed:.3f} rad/s'
    arm.row(f'damping leaves/joins, controller restart at rest: moved '
            f'{w.displacement * 1e3:.1f} mrad', w, 'at rest')


def test_reference_to_stale_and_trajectory_to_hold_stay_within_the_limits(arm):
    arm.start('plant_sim', 'velocity_controller', 'vibration_damping', 'mpc_planner')
    arm.wait_samples(500)
    q_goal = [-1.0, -0.7854, 1.5708]
    t0 = arm.mark()
    arm.send_goal(q_goal)
    assert arm.wait_reached(q_goal, 0.02), 'goal not reached'
    arm.kill('mpc_planner')                            # reference → stale at rest
    assert arm.wait_rest()
    w = arm.window(t0)
    assert w.peak_speed <= PLANNER_SPEED + SPEED_MARGIN, w.peak_text()
    arm.row('goal reached, then planner gone (reference → stale)', w, 'at rest')
