"""plant_sim's /tf, /tf_static and joint_states_full over real DDS: the tip composed from the
published frames is the plant's own forward kinematics for the same (stamp-matched) joint
state, elastic segments included."""
from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pytest

from flexarm_msgs_py import convert as cv
from flexarm_msgs_py.qos import topic_qos
from flexarm_msgs_py.topics import topic
from flexarm_nodes.models.registry import build_plant
from flexarm_nodes.sim.link_frames import FrameTree

pytestmark = pytest.mark.ros

ROBOT = 'tudora3'
TF_PERIOD_NS = 20_000_000            # tf_rate 50 Hz in sim time
Q0 = [0.4, -0.6, 1.0]                # a pose where gravity bends the forearm
HIT = 0.03                           # rad added to every passive joint: the arm rings


def listen(probe, key: str) -> None:
    spec = topic(key)
    probe.node.create_subscription(spec.msg_class(), spec.name, probe._recorder(key),
                                   topic_qos(key))


def plant_tip(plant, names, position) -> np.ndarray:
    """The plant's own FK (what arm_markers draw) at a full joint state given by name."""
    by_name = dict(zip(names, position))
    plant.reset([by_name[j] for j in plant.joint_names])
    plant.set_elastic_state([by_name[e] for e in plant.elastic_names])
    return plant.arm_polylines()[-1][-1]


def test_tip_from_tf_equals_the_plants_forward_kinematics(procs, probe):
    for key in ('tf', 'tf_static', 'joint_states_full'):
        listen(probe, key)
    plant = build_plant(ROBOT)
    rest = plant.elastic_rest(Q0)
    child = procs.start_node('plant_sim', 'plant_sim', params={
        'robot': ROBOT, 'clock_mode': 'freerun', 'max_rtf': 1.0, 'stop_after': 1.5,
        'wait_for_subscribers': 1, 'initial_q': Q0,
        'initial_elastic': [float(v) + HIT for v in rest]})
    assert probe.spin_until(lambda: child.proc.poll() is not None, 60)
    probe.spin_for(0.3)
    assert child.proc.returncode == 0
    assert probe.msgs['tf_static'] and probe.msgs['tf']

    static = [f for _, f in cv.read_tf_message(probe.msgs['tf_static'][-1])]
    assert ('world', 'base_link') in {(f.parent, f.child) for f in static}
    full = {cv.stamp_to_ns(m.header.stamp): m for m in probe.msgs['joint_states_full']}
    tf_stamps = [cv.stamp_to_ns(m.transforms[0].header.stamp) for m in probe.msgs['tf']]
    assert all(t % TF_PERIOD_NS == 0 for t in tf_stamps)
    assert all(b > a for a, b in zip(tf_stamps, tf_stamps[1:]))

    # every URDF link is on /tf or /tf_static, every movable URDF joint in joint_states_full
    urdf = ET.fromstring(probe.msgs['robot_description'][-1].data)
    moving = [f for _, f in cv.read_tf_message(probe.msgs['tf'][-1])]
    published = {f.child for f in static + moving} | {'base_link'}
    assert {lk.get('name') for lk in urdf.iter('link')} == published
    movable = {j.get('name') for j in urdf.iter('joint') if j.get('type') != 'fixed'}
    last = next(iter(full.values()))
    assert set(last.name) == movable and set(plant.elastic_names) < movable

    undeformed = build_plant(ROBOT)
    errors, deflections = [], []
    for msg, stamp in zip(probe.msgs['tf'], tf_stamps):
        if stamp not in full:
            continue
        tree = FrameTree(static + [f for _, f in cv.read_tf_message(msg)])
        _, p = tree.pose('forearm_tip', 'world')
        js = full[stamp]
        errors.append(np.linalg.norm(p - plant_tip(plant, js.name, js.position)))
        q = dict(zip(js.name, js.position))
        undeformed.reset([q[j] for j in undeformed.joint_names], static=False)
        undeformed.set_elastic_state(np.zeros(len(undeformed.elastic_names)))
        deflections.append(np.linalg.norm(p - undeformed.arm_polylines()[-1][-1]))
    assert len(errors) >= 10
    print(f'{len(errors)} stamp-matched /tf sets: max |tip_tf - tip_fk| = {max(errors):.2e} m, '
          f'tip deflection {min(deflections) * 1e3:.1f}..{max(deflections) * 1e3:.1f} mm')
    assert max(errors) < 1e-6
    assert max(deflections) > 5e-3       # the elastic segments are in the tree
