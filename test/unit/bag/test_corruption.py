"""Damaged bags: a flipped chunk byte is detected, a cut file is recovered."""
from __future__ import annotations

import shutil

import pytest
from mcap.reader import make_reader

from flexarm_nodes.bag.errors import BagCorruptError
from flexarm_nodes.bag.reader import BagReader
from flexarm_nodes.bag.recover import recover


def _chunks(path):
    with open(path, 'rb') as fh:
        return make_reader(fh).get_summary().chunk_indexes


def test_flipped_byte_in_a_chunk_is_detected(tmp_path, write_bag):
    bag = write_bag(tmp_path / 'run', n=3000, chunk_size=8192)
    chunk = _chunks(bag / 'run_0.mcap')[1]
    data = bytearray((bag / 'run_0.mcap').read_bytes())
    pos = chunk.chunk_start_offset + chunk.chunk_length // 2
    data[pos] ^= 0x10
    (bag / 'run_0.mcap').write_bytes(bytes(data))
    reader = BagReader(bag)
    with pytest.raises(BagCorruptError, match=r'run_0\.mcap: corrupt data') as err:
        reader.verify()
    assert '\n' not in str(err.value)


def test_cut_file_is_recovered_up_to_the_last_complete_chunk(tmp_path, write_bag):
    from rosbags.highlevel import AnyReader

    src = write_bag(tmp_path / 'src', n=5000, chunk_size=16384)
    chunks = _chunks(src / 'src_0.mcap')
    assert len(chunks) >= 4
    cut_in = chunks[-2]  # cut in the middle of the second-to-last chunk
    cut = cut_in.chunk_start_offset + cut_in.chunk_length // 2
    complete = [c for c in chunks if c.chunk_start_offset + c.chunk_length <= cut]
    last_time = max(c.message_end_time for c in complete)
    with BagReader(src) as reader:
        expected = sum(1 for m in reader.messages() if m.log_time <= last_time)
    crashed = tmp_path / 'crashed'
    crashed.mkdir()
    (crashed / 'src_0.mcap').write_bytes((src / 'src_0.mcap').read_bytes()[:cut])

    report = recover(crashed)
    assert report.files[0].status == 'recovered'
    assert report.messages >= 0.99 * expected
    with AnyReader([crashed]) as reader:
        got = [reader.deserialize(raw, c.msgtype) for c, _t, raw in reader.messages()]
        assert reader.connections[0].ext.offered_qos_profiles[0].depth == 100
    assert len(got) == report.messages
    assert [m.position[0] for m in got] == [float(k) for k in range(len(got))]
    assert (crashed / 'src_0.mcap.truncated').exists()


def test_writer_killed_before_close_leaves_a_recoverable_file(tmp_path, joint_state_cdr):
    from flexarm_nodes.bag.interfaces import TopicInfo
    from flexarm_nodes.bag.writer import BagWriter

    w = BagWriter(tmp_path / 'live', chunk_size=4096)
    w.add_topic(TopicInfo('/js', 'sensor_msgs/msg/JointState'))
    for k in range(2000):
        data, ns = joint_state_cdr(k)
        w.write('/js', data, ns)
    w._fh.flush()  # what the OS holds when the process dies: chunks written so far
    crashed = tmp_path / 'crashed'
    shutil.copytree(tmp_path / 'live', crashed)
    w.close()
    with pytest.raises(Exception, match='metadata.yaml'):
        BagReader(crashed)
    report = recover(crashed)
    assert 1500 < report.messages < 2000
    assert sum(BagReader(crashed).verify().values()) == report.messages


def test_recover_leaves_a_finalised_bag_untouched(tmp_path, write_bag):
    bag = write_bag(tmp_path / 'run', n=100, max_duration_ns=100_000_000)
    before = {p.name: p.read_bytes() for p in bag.glob('*.mcap')}
    report = recover(bag)
    assert {f.status for f in report.files} == {'ok'} and report.messages == 100
    assert {p.name: p.read_bytes() for p in bag.glob('*.mcap')} == before


def test_split_bag_with_a_cut_last_file_keeps_the_finished_files(tmp_path, write_bag):
    from rosbags.rosbag2 import Reader

    src = write_bag(tmp_path / 'run', n=3000, max_duration_ns=2_000_000_000, chunk_size=8192)
    files = sorted(src.glob('*.mcap'))
    assert len(files) == 3
    last = files[-1]
    last.write_bytes(last.read_bytes()[: last.stat().st_size // 2])
    (src / 'metadata.yaml').unlink()
    report = recover(src)
    assert [f.status for f in report.files] == ['ok', 'ok', 'recovered']
    assert report.files[0].messages == report.files[1].messages == 1000
    assert 0 < report.files[2].messages < 1000
    with Reader(src) as reader:
        assert sum(1 for _ in reader.messages()) == report.messages
