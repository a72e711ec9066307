"""Live recording over real DDS between real processes, read back by rosbags."""
from __future__ import annotations

import os
import signal

import pytest
import yaml

from flexarm_nodes.runtime.launcher import node_argv

pytestmark = pytest.mark.ros
N = 600


def _talker(count, rate=500):
    import sys
    from pathlib import Path

    return [sys.executable, str(Path(__file__).with_name('talker.py')), str(count), str(rate)]


def _count(values, name):
    return int(values.get(f'/flexarm/{name}.count', -1))


def test_live_recording_is_read_by_rosbags_with_counts_matching(tmp_path, procs,
                                                                status_watch):
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Reader

    bag = tmp_path / 'live'
    rec = procs.start('recorder', node_argv('recorder', params={'out': str(bag),
                                                                'exclude_regex': 'status$'}))
    procs.start('talker', _talker(N))
    values = status_watch(lambda v: _count(v, 'joint_states') >= N
                          and _count(v, 'tip_accel') >= N, procs=procs)
    assert values['lost'] == '0' and values['gaps'] == '0'
    os.kill(rec.proc.pid, signal.SIGTERM)
    assert rec.proc.wait(timeout=20) == 0

    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in meta['topics_with_message_count']}
    assert counts['/flexarm/joint_states'] == N and counts['/flexarm/tip_accel'] == N
    assert counts['/flexarm/robot_description'] == 1  # latched, transient local matched
    with Reader(bag) as reader:
        assert {c.topic: c.msgcount for c in reader.connections} == counts
        by_topic = {c.topic: c for c in reader.connections}
        assert by_topic['/flexarm/joint_states'].digest.startswith('RIHS01_')
        qos = by_topic['/flexarm/robot_description'].ext.offered_qos_profiles[0]
        assert qos.durability.name == 'TRANSIENT_LOCAL'
    with AnyReader([bag]) as reader:
        decoded = {}
        for conn, _t, raw in reader.messages():
            decoded.setdefault(conn.topic, []).append(reader.deserialize(raw, conn.msgtype))
    assert {k: len(v) for k, v in decoded.items()} == {k: v for k, v in counts.items() if v}
    assert [m.position[0] for m in decoded['/flexarm/joint_states']] == \
        [float(k) for k in range(N)]


def test_sigkill_then_recover_gives_a_readable_bag(tmp_path, procs, status_watch):
    from rosbags.highlevel import AnyReader

    from flexarm_nodes.cli.main import main as flexarm

    bag = tmp_path / 'killed'
    rec = procs.start('recorder', node_argv('recorder', params={'out': str(bag)}))
    procs.start('talker', _talker(3000, 1000))
    status_watch(lambda v: _count(v, 'joint_states') >= 2500, procs=procs)
    os.kill(rec.proc.pid, signal.SIGKILL)
    rec.proc.wait(timeout=10)
    assert not (bag / 'metadata.yaml').exists()
    assert flexarm(['bag', 'recover', str(bag)]) == 0
    with AnyReader([bag]) as reader:
        n = sum(1 for conn, _t, raw in reader.messages()
                if reader.deserialize(raw, conn.msgtype) is not None)
    assert n > 0


def test_flexarm_record_cli_splits_by_duration_and_finalises_on_sigint(tmp_path, procs,
                                                                      status_watch):
    import sys

    from rosbags.rosbag2 import Reader

    bag = tmp_path / 'cli'
    rec = procs.start('record', [sys.executable, '-m', 'flexarm_nodes.cli.main', 'record',
                                 '--out', str(bag), '-e', 'joint_states|tip_accel',
                                 '--max-duration', '0.4'])
    procs.start('talker', _talker(N))
    status_watch(lambda v: _count(v, 'joint_states') >= N and _count(v, 'tip_accel') >= N,
                 procs=procs)
    os.kill(rec.proc.pid, signal.SIGINT)
    assert rec.proc.wait(timeout=20) == 0
    files = sorted(p.name for p in bag.glob('*.mcap'))
    assert len(files) >= 3 and files[0] == 'cli_0.mcap'
    with Reader(bag) as reader:
        assert {c.topic: c.msgcount for c in reader.connections} == \
            {'/flexarm/joint_states': N, '/flexarm/tip_accel': N}
        assert sum(1 for _ in reader.messages()) == 2 * N
