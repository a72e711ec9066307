"""Write a bag from an in-process simulated run (plant core + bag writer, no DDS).

Used by the identify/report tests and the docs sample: the hub follows quintic point-to-point
moves through the given poses under a stiff PD hold (evaluated every internal step), rests
`rest_s` seconds at each pose (free decay of the link), and the run is stored as the plant
node would publish it: joint_states, strain, velocity_reference and pzt_voltage at
`sensor_rate`, serialized with rclpy.serialization.serialize_message. With `sensors` the
strain goes through the robot's gauge model (gain, offset, noise, quantisation, saturation:
the same SensorBank plant_sim uses), else the plant's true strain is stored.
"""
from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np


def quintic(t: float, q0: float, q1: float, T: float) -> tuple[float, float]:
    """Position and velocity of the rest-to-rest quintic q0 → q1 in T seconds."""
    s = min(max(t / T, 0.0), 1.0)
    p = 10 * s**3 - 15 * s**4 + 6 * s**5
    dp = (30 * s**2 - 60 * s**3 + 30 * s**4) / T
    return q0 + (q1 - q0) * p, (q1 - q0) * dp


def write_sample_bag(path: str | Path, robot: str = 'piezo_link',
                     poses: Sequence[float] = (0.3, 1.0), move_s: float = 0.5,
                     rest_s: float = 6.0, sensor_rate: float = 500.0, dt: float = 5e-4,
                     seed: int = 0, sensors: bool = True) -> dict:
    """Simulate and write the bag.

    Returns {'frequencies': plant.natural_frequencies() at the start pose [Hz],
    'at_pose': {pose: natural frequencies at that resting pose}, 'gauges': names}.
    """
    from rclpy.serialization import serialize_message

    from flexarm_msgs_py.convert import make_joint_state
    from flexarm_msgs_py.topics import DEFAULT_NAMESPACE, topic
    from flexarm_nodes.bag.interfaces import QosProfile, TopicInfo
    from flexarm_nodes.bag.writer import BagWriter
    from flexarm_nodes.models.registry import build_plant
    from flexarm_nodes.models.robot_facts import gauge_channels
    from flexarm_nodes.models.sensors import SensorBank

    plant = build_plant(robot, seed)
    bank = SensorBank(gauge_channels(plant), np.random.default_rng(seed)) if sensors else None
    n = plant.n_joints
    q_start = np.zeros(n)
    plant.reset(q_start, None, static=True)
    lin = plant.linearize(q_start)
    J = np.clip(np.diag(lin.M)[:n], 1e-9, None)
    w_h = 0.2 / dt
    kp, kd = J * w_h**2, 2 * 0.7 * J * w_h
    gauges = tuple(plant.gauge_names)
    joints = tuple(f'joint{i + 1}' for i in range(n))
    names = {k: f'{DEFAULT_NAMESPACE}/{topic(k).name}' for k in
             ('joint_states', 'strain', 'velocity_reference', 'pzt_voltage')}
    sub = max(1, int(round(1.0 / (sensor_rate * dt))))
    with BagWriter(path) as w:
        for key, name in names.items():
            w.add_topic(TopicInfo(name, topic(key).type, offered_qos=(QosProfile(),)))
        t, q_from, k = 0.0, q_start.copy(), 0
        for target in poses:
            q_to = np.full(n, float(target))
            for step in range(int(round((move_s + rest_s) / dt))):
                ref = [quintic(step * dt, a, b, move_s) for a, b in zip(q_from, q_to)]
                qr, dqr = np.array([r[0] for r in ref]), np.array([r[1] for r in ref])
                if k % sub == 0:
                    ns = int(round(t * 1e9))
                    q, dq = plant.joint_positions(), plant.joint_velocities()
                    msgs = {
                        'joint_states': make_joint_state(joints, ns, position=q, velocity=dq,
                                                         effort=plant.applied_torque()),
                        'strain': make_joint_state(gauges, ns, position=(
                            bank.measure(plant.strain()) if bank else plant.strain())),
                        'velocity_reference': make_joint_state(joints, ns, velocity=dqr),
                        'pzt_voltage': make_joint_state(('pzt',), ns, effort=[0.0]),
                    }
                    for key, msg in msgs.items():
                        w.write(names[key], serialize_message(msg), ns)
                tau = kp * (qr - plant.joint_positions()) + kd * (dqr - plant.joint_velocities())
                plant.step(dt, tau)
                t += dt
                k += 1
            q_from = q_to
    at_pose = {float(p): np.asarray(plant.natural_frequencies(np.full(n, float(p))))
               for p in poses}
    return {'frequencies': np.asarray(plant.natural_frequencies(q_start)), 'at_pose': at_pose,
            'gauges': gauges}
