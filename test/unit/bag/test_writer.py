"""BagWriter: rosbag2 v9 layout, read back by rosbags (Reader and AnyReader), splitting."""
from __future__ import annotations

import pytest
import yaml
from mcap.reader import make_reader

from flexarm_nodes.bag.errors import BagExistsError, BagStateError
from flexarm_nodes.bag.interfaces import TopicInfo
from flexarm_nodes.bag.reader import BagReader
from flexarm_nodes.bag.writer import BagWriter

JS = '/flexarm/joint_states'


def test_bag_is_read_back_by_rosbags_with_matching_counts(tmp_path, write_bag):
    from rosbags.highlevel import AnyReader
    from rosbags.rosbag2 import Reader

    bag = write_bag(tmp_path / 'run', n=1200)
    meta = yaml.safe_load((bag / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert meta['version'] == 9 and meta['storage_identifier'] == 'mcap'
    assert meta['relative_file_paths'] == ['run_0.mcap']
    assert meta['message_count'] == 1200
    qos = meta['topics_with_message_count'][0]['topic_metadata']['offered_qos_profiles']
    assert isinstance(qos, list) and qos[0]['reliability'] == 'reliable'
    with Reader(bag) as reader:
        assert [c.msgcount for c in reader.connections] == [1200]
        positions = [reader_msg for reader_msg in reader.messages()]
        assert len(positions) == 1200
    with AnyReader([bag]) as reader:
        decoded = [reader.deserialize(raw, c.msgtype) for c, _t, raw in reader.messages()]
    assert [m.position[0] for m in decoded] == [float(k) for k in range(1200)]
    assert decoded[10].header.stamp.nanosec == 20_000_000


def test_mcap_file_carries_profile_schema_channel_metadata_and_rosbag2_record(tmp_path,
                                                                              write_bag):
    bag = write_bag(tmp_path / 'run', n=10)
    with open(bag / 'run_0.mcap', 'rb') as fh:
        reader = make_reader(fh, validate_crcs=True)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        (schema,) = summary.schemas.values()
        (channel,) = summary.channels.values()
        assert schema.name == 'sensor_msgs/msg/JointState' and schema.encoding == 'ros2msg'
        text = schema.data.decode()
        assert '\n' + '=' * 80 + '\nMSG: std_msgs/Header\n' in text
        assert text.count('MSG: builtin_interfaces/Time') == 1
        assert channel.message_encoding == 'cdr'
        assert channel.metadata['topic_type_hash'].startswith('RIHS01_')
        assert yaml.safe_load(channel.metadata['offered_qos_profiles'])[0]['depth'] == 100
        assert [c.compression for c in summary.chunk_indexes] == ['zstd']
        records = list(reader.iter_metadata())
        assert records[0].name == 'rosbag2'
        inner = yaml.safe_load(records[0].metadata['serialized_metadata'])
        assert inner['message_count'] == 10
        msgs = list(reader.iter_messages())
    assert msgs[3][2].publish_time == msgs[3][2].log_time + 1000
    assert msgs[3][2].sequence == 4


def test_chunks_are_zstd_with_crc(tmp_path, write_bag):
    bag = write_bag(tmp_path / 'run', n=3000, chunk_size=4096)
    from mcap.records import Chunk
    from mcap.stream_reader import StreamReader

    with open(bag / 'run_0.mcap', 'rb') as fh:
        chunks = [r for r in StreamReader(fh, emit_chunks=True).records if isinstance(r, Chunk)]
    assert len(chunks) > 3
    assert all(c.compression == 'zstd' and c.uncompressed_crc != 0 for c in chunks)


def test_writer_refuses_to_overwrite(tmp_path, write_bag):
    write_bag(tmp_path / 'run', n=1)
    with pytest.raises(BagExistsError, match='already exists'):
        BagWriter(tmp_path / 'run')


def test_write_to_unknown_topic_or_after_close_is_refused(tmp_path):
    w = BagWriter(tmp_path / 'b')
    with pytest.raises(BagStateError, match="topic '/x' was not added"):
        w.write('/x', b'\0\1\0\0', 1)
    w.close()
    with pytest.raises(BagStateError, match='closed'):
        w.add_topic(TopicInfo('/x', 'std_msgs/msg/String'))


def test_split_by_duration_gives_numbered_files_read_as_one_bag(tmp_path, write_bag):
    from rosbags.rosbag2 import Reader

    bag = write_bag(tmp_path / 'run', n=1000, max_duration_ns=500_000_000)  # 2 s of data
    names = sorted(p.name for p in bag.glob('*.mcap'))
    assert names == ['run_0.mcap', 'run_1.mcap', 'run_2.mcap', 'run_3.mcap']
    with Reader(bag) as reader:
        assert sum(1 for _ in reader.messages()) == 1000
    md = BagReader(bag).metadata
    assert [f.message_count for f in md.files] == [250, 250, 250, 250]
    assert md.files[1].starting_time == 500_000_000


def test_split_by_size_keeps_files_near_the_limit(tmp_path, write_bag):
    bag = write_bag(tmp_path / 'run', n=4000, max_bytes=40_000)
    files = sorted(bag.glob('*.mcap'))
    assert len(files) >= 2
    assert all(f.stat().st_size < 40_000 + 20_000 for f in files[:-1])
    assert sum(BagReader(bag).verify().values()) == 4000
