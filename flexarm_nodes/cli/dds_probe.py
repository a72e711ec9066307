"""Run plant_sim as its own process and watch it over DDS (used by `flexarm demo` and
bench/plant_speed.py): samples received, the node's reported real-time factor."""
from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from flexarm_nodes.runtime.launcher import ProcessGroup


@dataclass(frozen=True)
class DdsRun:
    exit_code: int | None
    samples: int
    last_stamp_s: float
    node_rtf: float
    wall_s: float
    log: str


def run_plant_over_dds(params: dict, namespace: str = '/flexarm', timeout: float = 60.0,
                       log_dir: str | Path | None = None) -> DdsRun:
    """Start plant_sim with `params` (must include stop_after > 0), count its joint_states
    and read its last status until it exits or `timeout` wall seconds pass."""
    import rclpy
    from rclpy.experimental import EventsExecutor

    from flexarm_msgs_py import convert as cv
    from flexarm_msgs_py.qos import topic_qos
    from flexarm_msgs_py.topics import topic

    ctx = rclpy.Context()
    rclpy.init(context=ctx)
    node = rclpy.create_node('plant_probe', namespace=namespace, context=ctx)
    seen = {'n': 0, 'stamp': 0, 'rtf': float('nan')}

    def on_joints(msg):
        seen['n'] += 1
        seen['stamp'] = cv.stamp_to_ns(msg.header.stamp)

    def on_status(msg):
        for e in cv.read_status(msg):
            if e.name == 'plant_sim' and 'real_time_factor' in e.values:
                seen['rtf'] = float(e.values['real_time_factor'])

    node.create_subscription(topic('joint_states').msg_class(), topic('joint_states').name,
                             on_joints, topic_qos('joint_states'))
    node.create_subscription(topic('status').msg_class(), topic('status').name, on_status,
                             topic_qos('status'))
    for key in ('strain', 'tip_accel'):  # plant_sim waits for readers on every sensor topic
        node.create_subscription(topic(key).msg_class(), topic(key).name, lambda _m: None,
                                 topic_qos(key))
    ex = EventsExecutor(context=ctx)
    ex.add_node(node)
    group = ProcessGroup(log_dir=log_dir)
    t0 = time.monotonic()
    try:
        from flexarm_nodes.runtime.launcher import node_argv

        child = group.start('plant_sim', node_argv('plant_sim', params, namespace))
        while child.proc.poll() is None and time.monotonic() - t0 < timeout:
            ex.spin_once(timeout_sec=0.05)
        end = time.monotonic() + 0.3
        while time.monotonic() < end:
            ex.spin_once(timeout_sec=0.05)
    finally:
        codes = group.stop()
        log = group.log_text('plant_sim')
        ex.shutdown()
        node.destroy_node()
        rclpy.shutdown(context=ctx)
    return DdsRun(codes.get('plant_sim'), seen['n'], seen['stamp'] * 1e-9, seen['rtf'],
                  time.monotonic() - t0, log)
