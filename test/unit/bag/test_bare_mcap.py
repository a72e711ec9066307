"""A bare .mcap file (ros2 profile, no metadata.yaml) is a bag: info reconstructs the metadata.

Files are written by mcap-ros2-support's writer (as Foxglove tools do) and by the plain mcap
writer (rosbag2-like channel metadata, with and without a statistics record).
"""
from __future__ import annotations

import pytest
import yaml
from mcap.writer import Writer

from flexarm_nodes.bag.interfaces import QosProfile
from flexarm_nodes.bag.reader import BagReader, bag_info
from flexarm_nodes.bag.recover import recover
from flexarm_nodes.cli.main import main

from .conftest import JOINT_STATES


def _joint_state(k: int) -> dict:
    ns = k * 2_000_000
    return {'header': {'stamp': {'sec': ns // 10**9, 'nanosec': ns % 10**9}, 'frame_id': ''},
            'name': ['j1'], 'position': [0.1 * k], 'velocity': [], 'effort': []}


def write_with_mcap_ros2(path, n: int = 50):
    """n JointStates, log time = stamp + 1 s, by mcap-ros2-support's writer."""
    from mcap_ros2.writer import Writer as Ros2Writer

    from flexarm_nodes.bag.msgdefs import message_definition

    with open(path, 'wb') as fh:
        w = Ros2Writer(fh)
        schema = w.register_msgdef('sensor_msgs/msg/JointState',
                                   message_definition('sensor_msgs/msg/JointState'))
        for k in range(n):
            t = 1_000_000_000 + k * 2_000_000
            w.write_message(JOINT_STATES, schema, _joint_state(k), log_time=t, publish_time=t,
                            sequence=k)
        w.finish()
    return path


def write_with_mcap(path, joint_state_cdr, n: int = 40, statistics: bool = True,
                    schema_name: str = 'sensor_msgs/JointState', encoding: str = 'cdr'):
    """n JointStates by the plain mcap writer, rosbag2's channel metadata keys set."""
    from flexarm_nodes.bag.msgdefs import message_definition

    qos = yaml.safe_dump([QosProfile(reliability='best_effort').to_dict()])
    with open(path, 'wb') as fh:
        w = Writer(fh, use_statistics=statistics, use_summary_offsets=statistics)
        w.start(profile='ros2', library='test')
        sid = w.register_schema(schema_name, 'ros2msg',
                                message_definition('sensor_msgs/msg/JointState').encode())
        cid = w.register_channel(JOINT_STATES, encoding, sid, {
            'offered_qos_profiles': qos, 'topic_type_hash': 'RIHS01_' + 'ab' * 32})
        for k in range(n):
            data, ns = joint_state_cdr(k)
            w.add_message(cid, ns + 5, data, ns, sequence=k)
        w.finish()
    return path


def test_mcap_ros2_file_reads_as_a_bag(tmp_path):
    f = write_with_mcap_ros2(tmp_path / 'foxglove.mcap')
    info = bag_info(f)
    assert info.bare and info.path == f
    assert info.message_count == 50
    assert info.start_ns == 1_000_000_000 and info.duration_ns == 49 * 2_000_000
    (t,) = info.topics
    assert (t.name, t.type, t.count) == (JOINT_STATES, 'sensor_msgs/msg/JointState', 50)
    assert t.rate_hz == pytest.approx(500.0)
    assert BagReader(f).verify() == {JOINT_STATES: 50}


@pytest.mark.parametrize('statistics', [True, False])
def test_plain_mcap_file_metadata_is_reconstructed(tmp_path, joint_state_cdr, statistics):
    f = write_with_mcap(tmp_path / 'plain.mcap', joint_state_cdr, statistics=statistics)
    reader = BagReader(f)
    md = reader.metadata
    (t,) = md.topics
    assert t.type == 'sensor_msgs/msg/JointState'  # pkg/Type read as pkg/msg/Type
    assert t.serialization_format == 'cdr'
    assert t.offered_qos == (QosProfile(reliability='best_effort'),)
    assert t.type_hash == 'RIHS01_' + 'ab' * 32
    assert md.counts == {JOINT_STATES: 40}
    assert [(fs.path, fs.message_count, fs.starting_time, fs.duration) for fs in md.files] \
        == [('plain.mcap', 40, 5, 39 * 2_000_000)]
    assert [m.log_time for m in reader.messages()][:2] == [5, 2_000_005]


def test_bag_info_cli_accepts_a_bare_file(tmp_path, joint_state_cdr, capsys):
    f = write_with_mcap(tmp_path / 'plain.mcap', joint_state_cdr)
    assert main(['bag', 'info', str(f), '--check']) == 0
    out = capsys.readouterr().out
    assert 'bare MCAP file' in out and JOINT_STATES in out and 'all chunks valid' in out


def test_a_file_inside_a_bag_directory_is_that_bag(tmp_path, write_bag):
    bag = write_bag(tmp_path / 'b', n=10)
    reader = BagReader(bag / 'b_0.mcap')
    assert reader.bare is None and reader.path == bag


@pytest.mark.parametrize('damage, text', [
    ('json', "message encoding 'json', expected cdr"),
    ('garbage', 'not an MCAP file'),
    ('truncated', 'unreadable'),
])
def test_bad_bare_file_exits_2_with_one_line(tmp_path, joint_state_cdr, capsys, damage, text):
    f = tmp_path / 'x.mcap'
    if damage == 'json':
        write_with_mcap(f, joint_state_cdr, encoding='json')
    elif damage == 'garbage':
        f.write_bytes(b'\x00' * 64)
    else:
        write_with_mcap(f, joint_state_cdr)
        f.write_bytes(f.read_bytes()[:200])
    assert main(['bag', 'info', str(f)]) == 2
    err = capsys.readouterr().err
    assert err.startswith('flexarm bag info: ') and text in err and err.count('\n') == 1


def test_recover_still_keeps_channel_qos(tmp_path, joint_state_cdr):
    d = tmp_path / 'crashed'
    d.mkdir()
    write_with_mcap(d / 'crashed_0.mcap', joint_state_cdr)
    recover(d)
    (t,) = BagReader(d).metadata.topics
    assert t.offered_qos == (QosProfile(reliability='best_effort'),)
