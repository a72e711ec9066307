"""The action server's bookkeeping on a real rclpy node (no planner): goals ending in every
way, one after another, log and resolve without error."""
import pytest

from flexarm_nodes.planning.goal_action import ActionGoals, GoalOutcome, ResultCode

pytestmark = pytest.mark.ros     # nodes/goal_action_server.py imports rclpy


def test_outcomes_of_every_kind_in_turn_are_logged_and_resolved(ros_context):
    import rclpy
    from rclpy.task import Future

    from flexarm_nodes.nodes.goal_action_server import GoalActionServer

    node = rclpy.create_node('action_server_test', context=ros_context)
    try:
        server = GoalActionServer(node, ActionGoals(session=None), 0.1, lambda event: None)
        outcomes = [GoalOutcome('a', 'succeeded', ResultCode.SUCCESS, 'reached'),
                    GoalOutcome('b', 'aborted', ResultCode.STOPPED, 'preempted by goal c'),
                    GoalOutcome('c', 'canceled', ResultCode.CANCELED, 'canceled: at rest'),
                    GoalOutcome('d', 'aborted', ResultCode.INVALID_GOAL, 'goal: bad')]
        futures = {o.goal_id: Future() for o in outcomes}
        server._handles = {gid: (None, f) for gid, f in futures.items()}
        for outcome in outcomes + outcomes:        # every severity, twice, same call sites
            server._end([outcome])
        assert all(futures[o.goal_id].result() is o for o in outcomes)
        server.close()
    finally:
        node.destroy_node()
