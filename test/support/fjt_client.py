"""A FollowJointTrajectory client in its own process, for the integration tests: sends the
goals of a JSON plan to velocity_controller's follow_joint_trajectory and prints one JSON
line per event (server, response, feedback, cancel, result). Exit code 0 once every sent
goal has a result, 1 at the deadline.

Plan: {"goals": [GOAL, ...], "cancel_after_feedback": K | null, "timeout": S}. GOAL:
{"joint_names": [...], "points": [{"t": s, "positions": [...], "velocities": [...]}],
"stamp_ns": 0, "path_tolerance": [{"name": j, "position": p, "velocity": v}],
"goal_tolerance": [...], "goal_time_tolerance": s, "send_after_feedback": K}. Goal i > 0 is
sent once goal i − 1 has had K feedback messages; with cancel_after_feedback the last goal
is canceled after K of its feedback messages.

    python test/support/fjt_client.py --namespace /flexarm PLAN_JSON
"""
from __future__ import annotations

import argparse
import json
import sys
import time

STATUS = {4: 'SUCCEEDED', 5: 'CANCELED', 6: 'ABORTED'}


def emit(**event) -> None:
    print(json.dumps(event), flush=True)


def build_goal(spec: dict):
    from builtin_interfaces.msg import Duration
    from control_msgs.action import FollowJointTrajectory
    from control_msgs.msg import JointTolerance
    from trajectory_msgs.msg import JointTrajectoryPoint

    def duration(s: float) -> Duration:
        ns = int(round(s * 1e9))
        return Duration(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)

    goal = FollowJointTrajectory.Goal()
    goal.trajectory.joint_names = list(spec['joint_names'])
    stamp = int(spec.get('stamp_ns', 0))
    goal.trajectory.header.stamp.sec = stamp // 1_000_000_000
    goal.trajectory.header.stamp.nanosec = stamp % 1_000_000_000
    for p in spec['points']:
        pt = JointTrajectoryPoint()
        pt.positions = [float(x) for x in p['positions']]
        pt.velocities = [float(x) for x in p.get('velocities', [])]
        pt.time_from_start = duration(float(p['t']))
        goal.trajectory.points.append(pt)
    for key in ('path_tolerance', 'goal_tolerance'):
        getattr(goal, key).extend(JointTolerance(name=t['name'],
                                                 position=float(t.get('position', 0.0)),
                                                 velocity=float(t.get('velocity', 0.0)))
                                  for t in spec.get(key, []))
    goal.goal_time_tolerance = duration(float(spec.get('goal_time_tolerance', 0.0)))
    return goal


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--namespace', default='/flexarm')
    ap.add_argument('plan')
    args = ap.parse_args(argv)
    plan = json.loads(args.plan)

    import rclpy
    from control_msgs.action import FollowJointTrajectory
    from rclpy.action import ActionClient
    from rclpy.experimental import EventsExecutor

    from flexarm_msgs_py.topics import action
    from flexarm_nodes.runtime.env import apply_ros_defaults

    apply_ros_defaults()
    rclpy.init()
    node = rclpy.create_node('fjt_client', namespace=args.namespace)
    client = ActionClient(node, FollowJointTrajectory, action('follow_joint_trajectory').name)
    executor = EventsExecutor()
    executor.add_node(node)
    deadline = time.monotonic() + float(plan.get('timeout', 120.0))
    goals = plan['goals']
    feedback = [0] * len(goals)
    handles: dict[int, object] = {}
    results: dict[int, object] = {}
    canceled = False

    def spin_until(cond) -> bool:
        while time.monotonic() < deadline and not cond():
            executor.spin_once(timeout_sec=0.05)
        return cond()

    def on_feedback(i):
        def cb(msg):
            feedback[i] += 1
            f = msg.feedback
            emit(event='feedback', goal=i, names=list(f.joint_names),
                 t=f.desired.time_from_start.sec + f.desired.time_from_start.nanosec * 1e-9,
                 desired=list(f.desired.positions), actual=list(f.actual.positions),
                 error=list(f.error.positions))
        return cb

    def on_result(i):
        def cb(future):
            r = future.result()
            results[i] = r
            emit(event='result', goal=i, status=STATUS.get(r.status, str(r.status)),
                 error_code=r.result.error_code, error_string=r.result.error_string)
        return cb

    def send(i: int) -> None:
        future = client.send_goal_async(build_goal(goals[i]), feedback_callback=on_feedback(i))
        emit(event='sent', goal=i)
        spin_until(future.done)
        if not future.done():
            return
        handle = future.result()
        emit(event='response', goal=i, accepted=bool(handle.accepted))
        if handle.accepted:
            handles[i] = handle
            handle.get_result_async().add_done_callback(on_result(i))

    code = 1
    try:
        if not client.wait_for_server(timeout_sec=max(deadline - time.monotonic(), 0.1)):
            emit(event='error', message='no follow_joint_trajectory server')
            return 1
        emit(event='server')
        for i in range(len(goals)):
            if i > 0:
                k = int(goals[i].get('send_after_feedback', 0))
                spin_until(lambda i=i, k=k: feedback[i - 1] >= k or (i - 1) in results)
            send(i)
        k = plan.get('cancel_after_feedback')
        last = len(goals) - 1
        if k is not None and last in handles:
            spin_until(lambda: feedback[last] >= int(k) or last in results)
            if last not in results:
                handles[last].cancel_goal_async()
                canceled = True
                emit(event='cancel', goal=last)
        spin_until(lambda: all(i in results for i in handles))
        code = 0 if all(i in results for i in handles) and len(handles) == len(goals) \
            else 1
        if code:
            emit(event='error', message='deadline: not every goal has a result',
                 canceled=canceled)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
