"""Live graph with plant_sim: recorded bag read by rosbags; modes identified from it."""
from __future__ import annotations

import os
import signal

import numpy as np
import pytest
import yaml

from flexarm_nodes.cli.main import main
from flexarm_nodes.runtime.launcher import node_argv

pytestmark = pytest.mark.ros
STOP_AFTER = 5.0


def test_plant_sim_free_decay_recorded_and_identified(tmp_path, procs, status_watch):
    """piezo_link with a free hub (zero torque) and mode 1 excited: the identified frequency
    and damping match the eigenvalues of the plant's linearisation (hub free)."""
    from rosbags.highlevel import AnyReader

    from flexarm_nodes.models.registry import build_plant

    bag = tmp_path / 'live'
    rec = procs.start('recorder', node_argv('recorder', params={'out': str(bag)}))
    plant = procs.start('plant_sim', node_argv('plant_sim', params={
        'robot': 'piezo_link', 'clock_mode': 'realtime', 'stale_behavior': 'zero_torque',
        'initial_elastic': [0.001, 0.0, 0.0], 'stop_after': STOP_AFTER,
        'wait_for_subscribers': 1}))
    n = int(STOP_AFTER * 500)
    seen, last = [], [None]

    def done(v):
        """plant_sim finished and the recorder's strain count is stable over two status
        messages (the recorder may have subscribed to strain a few samples after
        joint_states, whose subscription started the plant)."""
        if v is not last[0]:
            last[0] = v
            seen.append(int(v.get('/flexarm/strain.count', 0)))
        return plant.proc.poll() is not None and int(v.get('/flexarm/joint_states.count', 0)) \
            >= n and len(seen) > 2 and seen[-1] == seen[-2] >= n - 100

    status_watch(done, timeout=60)
    os.kill(rec.proc.pid, signal.SIGINT)
    assert rec.proc.wait(timeout=20) == 0

    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in meta['topics_with_message_count'] if t['message_count']}
    with AnyReader([bag]) as reader:
        got = {}
        for conn, _t, raw in reader.messages():
            reader.deserialize(raw, conn.msgtype)
            got[conn.topic] = got.get(conn.topic, 0) + 1
    assert got == counts
    assert counts['/flexarm/robot_description'] == 1

    out = tmp_path / 'modes.yaml'
    assert main(['identify', str(bag), '--out', str(out), '--rest-speed', '5']) == 0
    (mode,) = yaml.safe_load(out.read_text())['identified_modes']['modes']
    A, _B = build_plant('piezo_link', 0).linearize().state_space()
    ev = np.linalg.eigvals(A)
    first = min((e for e in ev if e.imag > 1e-6), key=abs)
    assert mode['frequency_hz'] == pytest.approx(abs(first) / (2 * np.pi), rel=0.02)
    assert mode['damping_ratio'] == pytest.approx(-first.real / abs(first), rel=0.15)
