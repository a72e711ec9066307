"""rosbag2 v9 MCAP bag writer (plain ``mcap`` Writer; format in docs/bags.md).

Per file ``<name>_<i>.mcap``: header profile ``ros2``; zstd chunks with CRCs; per message type
one schema (name ``pkg/msg/Type``, encoding ``ros2msg``, full nested definition text); per topic
one channel (message_encoding ``cdr``; metadata ``offered_qos_profiles`` = the YAML list as text
and ``topic_type_hash`` = RIHS01); a ``rosbag2`` metadata record with ``serialized_metadata`` =
the bag metadata YAML at the time the file is closed (and ``ROS_DISTRO``, which older
rosbag2 readers look for). ``metadata.yaml`` beside the files is
written when a file is split off and on close.
"""
from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import BinaryIO

import yaml
from mcap.writer import CompressionType, Writer

from flexarm_nodes.bag.errors import BagExistsError, BagStateError, MessageDefinitionError
from flexarm_nodes.bag.interfaces import TopicInfo
from flexarm_nodes.bag.metadata import (
    MCAP_RECORD_KEY,
    MCAP_RECORD_NAME,
    BagMetadata,
    FileStats,
)
from flexarm_nodes.bag.msgdefs import message_definition

LIBRARY = 'flexarm-bag 1 (rosbag2 v9 compatible)'
DEFAULT_CHUNK_SIZE = 1 << 20


def qos_yaml(info: TopicInfo) -> str:
    """Channel metadata ``offered_qos_profiles``: the YAML list, as rosbag2 dumps it."""
    if not info.offered_qos:
        return ''
    return yaml.safe_dump([q.to_dict() for q in info.offered_qos], sort_keys=False,
                          default_flow_style=False)


class BagWriter:
    """Write a rosbag2 MCAP bag directory; a context manager.

    path: the bag directory; it must not exist (BagExistsError otherwise — never overwrites).
    max_bytes: split to a new file once the current one reaches this size (0 = never); the
    split happens at the next chunk boundary, so files exceed it by at most one chunk.
    max_duration_ns: split once a file spans this much log time (0 = never).
    definition: type name → ros2msg text (default: from the installed share folders).
    custom_data: stored in metadata.yaml ``custom_data``.

    Methods may be called until :meth:`close`; afterwards they raise BagStateError.
    """

    def __init__(self, path: str | Path, *, max_bytes: int = 0, max_duration_ns: int = 0,
                 chunk_size: int = DEFAULT_CHUNK_SIZE,
                 definition: Callable[[str], str] | None = None,
                 custom_data: dict[str, str] | None = None) -> None:
        self.path = Path(path)
        if self.path.exists():
            raise BagExistsError(f'{self.path}: already exists (bags are never overwritten)')
        if max_bytes < 0 or max_duration_ns < 0:
            raise ValueError('max_bytes and max_duration_ns must be >= 0 (0 = no split)')
        self.path.mkdir(parents=True)
        self.name = self.path.name
        self.max_bytes = int(max_bytes)
        self.max_duration_ns = int(max_duration_ns)
        self.chunk_size = int(chunk_size)
        if self.max_bytes:
            self.chunk_size = max(4096, min(self.chunk_size, self.max_bytes // 4))
        self._definition = definition or message_definition
        self.metadata = BagMetadata(custom_data=dict(custom_data or {}))
        self._defs: dict[str, str] = {}
        self._fh: BinaryIO | None = None
        self._mcap: Writer | None = None
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._closed = False
        self._open_file()

    # -- files ---------------------------------------------------------------------------
    def _open_file(self) -> None:
        index = len(self.metadata.files)
        rel = f'{self.name}_{index}.mcap'
        self._fh = open(self.path / rel, 'xb')  # noqa: SIM115 - closed in _close_file
        self._mcap = Writer(self._fh, chunk_size=self.chunk_size,
                            compression=CompressionType.ZSTD, enable_crcs=True)
        self._mcap.start(profile='ros2', library=LIBRARY)
        self._schemas, self._channels = {}, {}
        self.metadata.files.append(FileStats(rel))
        for info in self.metadata.topics:
            self._register(info)

    def _close_file(self) -> None:
        if self._mcap is None:
            return
        self._mcap.add_metadata(MCAP_RECORD_NAME, {MCAP_RECORD_KEY: self.metadata.dump(),
                                                   'ROS_DISTRO': self.metadata.ros_distro})
        self._mcap.finish()
        self._fh.close()
        self._mcap, self._fh = None, None

    def _register(self, info: TopicInfo) -> None:
        if info.type not in self._schemas:
            self._schemas[info.type] = self._mcap.register_schema(
                name=info.type, encoding='ros2msg',
                data=self._defs[info.type].encode('utf-8'))
        self._channels[info.name] = self._mcap.register_channel(
            topic=info.name, message_encoding=info.serialization_format,
            schema_id=self._schemas[info.type],
            metadata={'offered_qos_profiles': qos_yaml(info),
                      'topic_type_hash': info.type_hash})

    def _check_open(self) -> None:
        if self._closed:
            raise BagStateError(f'{self.path}: writer is closed')

    # -- public --------------------------------------------------------------------------
    @property
    def current_file(self) -> Path:
        return self.path / self.metadata.files[-1].path

    def has_topic(self, name: str) -> bool:
        return name in self._channels

    def add_topic(self, info: TopicInfo, definition: str | None = None) -> None:
        """Add a topic (before writing to it). Re-adding the same name is ignored.

        Raises MessageDefinitionError when the type's definition cannot be found and none is
        given, BagStateError after close.
        """
        self._check_open()
        if info.name in self._channels:
            return
        if info.type not in self._defs:
            self._defs[info.type] = definition if definition is not None else \
                self._definition(info.type)
        if not info.type_hash:
            try:
                from flexarm_nodes.bag.msgdefs import type_hash
                info = replace(info, type_hash=type_hash(info.type))
            except MessageDefinitionError:
                pass
        self.metadata.topics.append(info)
        self.metadata.counts[info.name] = 0
        self._register(info)

    def write(self, topic: str, data: bytes, log_time: int, publish_time: int | None = None,
              sequence: int = 0) -> None:
        """Store one message (CDR bytes untouched); times in int64 nanoseconds.

        Raises BagStateError for an unknown topic or after close.
        """
        self._check_open()
        channel = self._channels.get(topic)
        if channel is None:
            raise BagStateError(f'{self.path}: topic {topic!r} was not added')
        stats = self.metadata.files[-1]
        if stats.message_count and self._should_split(stats, log_time):
            self.split()
            stats = self.metadata.files[-1]
            channel = self._channels[topic]
        self._mcap.add_message(channel_id=channel, log_time=int(log_time), data=bytes(data),
                               publish_time=int(log_time if publish_time is None
                                                else publish_time),
                               sequence=int(sequence) & 0xFFFFFFFF)
        stats.add(int(log_time))
        self.metadata.counts[topic] += 1

    def _should_split(self, stats: FileStats, log_time: int) -> bool:
        if self.max_duration_ns and log_time - stats.starting_time >= self.max_duration_ns:
            return True
        return bool(self.max_bytes) and self._fh.tell() >= self.max_bytes

    def split(self) -> None:
        """Finish the current file and continue in ``<name>_<i+1>.mcap``."""
        self._check_open()
        self._close_file()
        self.metadata.write(self.path)
        self._open_file()

    def close(self) -> None:
        """Finish the last file and write metadata.yaml. Safe to call twice."""
        if self._closed:
            return
        self._closed = True
        self._close_file()
        self.metadata.write(self.path)

    def __enter__(self) -> BagWriter:
        return self

    def __exit__(self, *exc) -> None:
        self.close()
