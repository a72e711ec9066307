"""A bare ``.mcap`` file (ros2 profile, no ``metadata.yaml`` beside it) read as a bag.

Foxglove, mcap-ros2-support or rosbag2 without its metadata write such files. What
metadata.yaml would say is reconstructed from the MCAP summary:

- topics: one per channel topic; type = the schema name (``pkg/Type`` is read as
  ``pkg/msg/Type``); serialization format = the channel's message encoding (must be ``cdr``);
  offered QoS and type hash from the channel metadata keys rosbag2 writes
  (``offered_qos_profiles``, ``topic_type_hash``), else none / empty;
- counts, first log time and duration from the summary statistics, or from one pass over
  the messages when the file has no statistics record.

The file's embedded ``rosbag2`` metadata record, when there is one, is not used: the summary
describes the file as it is (renamed, cut or rewritten files included).
"""
from __future__ import annotations

from pathlib import Path

import yaml
from mcap.records import Channel, Schema

from flexarm_nodes.bag.errors import BagFormatError
from flexarm_nodes.bag.interfaces import QosProfile, TopicInfo
from flexarm_nodes.bag.metadata import BagMetadata, FileStats

#: Message encodings accepted on a ros2-profile channel.
ROS2_MESSAGE_ENCODING = 'cdr'


def ros2_type_name(schema_name: str) -> str:
    """'pkg/msg/Type' for a schema name given as 'pkg/msg/Type' or 'pkg/Type'."""
    parts = schema_name.split('/')
    if len(parts) == 2 and all(parts):
        return f'{parts[0]}/msg/{parts[1]}'
    return schema_name


def topic_info(channel: Channel, schema: Schema | None) -> TopicInfo:
    """TopicInfo of one MCAP channel (QoS and type hash from rosbag2's channel metadata;
    unparsable QoS text counts as none)."""
    qos: tuple[QosProfile, ...] = ()
    text = channel.metadata.get('offered_qos_profiles', '')
    if text:
        try:
            qos = tuple(QosProfile.from_dict(q) for q in (yaml.safe_load(text) or []))
        except (yaml.YAMLError, BagFormatError, TypeError):
            qos = ()
    return TopicInfo(channel.topic, ros2_type_name(schema.name) if schema else '',
                     channel.message_encoding, qos, channel.metadata.get('topic_type_hash', ''))


def metadata_from_summary(path: Path, summary, log_times=None) -> BagMetadata:
    """BagMetadata for the single file `path` from its MCAP `summary`.

    `log_times`: a callable returning an iterator of (channel id, log time) pairs, used when
    the summary has no statistics. Raises BagFormatError for a channel that is not CDR.
    """
    md = BagMetadata()
    topics: dict[str, TopicInfo] = {}
    for cid in sorted(summary.channels):
        channel = summary.channels[cid]
        if channel.message_encoding != ROS2_MESSAGE_ENCODING:
            raise BagFormatError(f'{path}: topic {channel.topic} has message encoding '
                                 f'{channel.message_encoding!r}, expected '
                                 f'{ROS2_MESSAGE_ENCODING}')
        if channel.topic not in topics:
            topics[channel.topic] = topic_info(channel, summary.schemas.get(channel.schema_id))
            md.counts[channel.topic] = 0
    md.topics = list(topics.values())
    stats = FileStats(path.name)
    st = summary.statistics
    if st is not None:
        for cid, n in st.channel_message_counts.items():
            name = summary.channels[cid].topic
            md.counts[name] = md.counts.get(name, 0) + int(n)
        stats.message_count = int(st.message_count)
        if st.message_count:
            stats.starting_time = int(st.message_start_time)
            stats.duration = int(st.message_end_time) - int(st.message_start_time)
    elif log_times is not None:
        for cid, t in log_times():
            name = summary.channels[cid].topic
            md.counts[name] = md.counts.get(name, 0) + 1
            stats.add(t)
    md.files = [stats]
    md.custom_data = {'reconstructed_from': 'mcap summary (no metadata.yaml)'}
    return md
