"""Rebuild a finalised bag after a crash (SIGKILL, power loss): ``flexarm bag recover DIR``.

Every ``<name>_<i>.mcap`` in the directory is checked. A finalised file (summary present, all
chunks valid) is kept as is. A file without summary is read record by record (no seeking, no
index: the mcap stream reader, i.e. what ``log_time_order=False`` gives) up to the last
complete chunk whose CRC checks out; the salvaged schemas, channels (QoS and type hash
metadata included) and messages are rewritten to a finalised file, and the original is kept
beside it as ``<file>.truncated``. Finally metadata.yaml is rebuilt from all files.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap.writer import CompressionType, Writer

from flexarm_nodes.bag.bare_mcap import topic_info
from flexarm_nodes.bag.errors import BagFormatError
from flexarm_nodes.bag.interfaces import TopicInfo
from flexarm_nodes.bag.metadata import (
    MCAP_RECORD_KEY,
    MCAP_RECORD_NAME,
    BagMetadata,
    FileStats,
)
from flexarm_nodes.bag.reader import check_mcap_file
from flexarm_nodes.bag.writer import DEFAULT_CHUNK_SIZE, LIBRARY

_INDEX_RE = re.compile(r'^(.*)_(\d+)\.mcap$')


@dataclass
class FileOutcome:
    path: str
    status: str  # 'ok' (finalised, untouched) or 'recovered'
    messages: int
    error: str = ''


@dataclass
class RecoverReport:
    directory: Path
    files: list[FileOutcome] = field(default_factory=list)

    @property
    def messages(self) -> int:
        return sum(f.messages for f in self.files)

    def text(self) -> str:
        lines = [f'{self.directory}: {self.messages} messages in {len(self.files)} file(s)']
        for f in self.files:
            extra = f' (stopped at: {f.error})' if f.error else ''
            lines.append(f'  {f.path}: {f.status}, {f.messages} messages{extra}')
        return '\n'.join(lines)


@dataclass
class _Content:
    schemas: dict[int, Schema] = field(default_factory=dict)
    channels: dict[int, Channel] = field(default_factory=dict)
    messages: list[Message] = field(default_factory=list)
    error: str = ''


def bag_files(directory: Path) -> list[Path]:
    """The ``*_<i>.mcap`` files of a directory, by index."""
    found = []
    for p in directory.glob('*.mcap'):
        m = _INDEX_RE.match(p.name)
        if m:
            found.append((int(m.group(2)), p))
    return [p for _, p in sorted(found)]


def _read_finalised(path: Path) -> _Content | None:
    """All content of a finalised, valid file; None if it is not both."""
    try:
        with open(path, 'rb') as fh:
            reader = make_reader(fh, validate_crcs=True)
            summary = reader.get_summary()
            if summary is None:
                return None
            content = _Content(dict(summary.schemas), dict(summary.channels))
            for _s, _c, msg in reader.iter_messages(log_time_order=False):
                content.messages.append(msg)
            return content
    except Exception:  # noqa: BLE001 - anything wrong means: salvage instead
        return None


def _salvage(path: Path) -> _Content:
    """Records up to the last complete, CRC-valid chunk of a file without summary."""
    content = _Content()
    with open(path, 'rb') as fh:
        try:
            for record in StreamReader(fh, validate_crcs=True).records:
                if isinstance(record, Schema):
                    content.schemas[record.id] = record
                elif isinstance(record, Channel):
                    content.channels[record.id] = record
                elif isinstance(record, Message):
                    content.messages.append(record)
        except Exception as err:  # noqa: BLE001 - truncation/corruption ends the salvage
            text = str(err).splitlines()[0] if str(err) else ''
            content.error = f'{type(err).__name__}: {text}'.rstrip(': ')
    known = set(content.channels)
    content.messages = [m for m in content.messages if m.channel_id in known]
    return content


def _rewrite(path: Path, content: _Content, md: BagMetadata) -> None:
    tmp = path.with_name(path.name + '.recovering')
    with open(tmp, 'wb') as fh:
        w = Writer(fh, chunk_size=DEFAULT_CHUNK_SIZE, compression=CompressionType.ZSTD,
                   enable_crcs=True)
        w.start(profile='ros2', library=LIBRARY)
        schema_ids = {sid: w.register_schema(s.name, s.encoding, s.data)
                      for sid, s in content.schemas.items()}
        channel_ids = {cid: w.register_channel(c.topic, c.message_encoding,
                                               schema_ids.get(c.schema_id, 0),
                                               dict(c.metadata))
                       for cid, c in content.channels.items()}
        for m in sorted(content.messages, key=lambda m: m.log_time):
            w.add_message(channel_ids[m.channel_id], m.log_time, m.data, m.publish_time,
                          m.sequence)
        w.add_metadata(MCAP_RECORD_NAME, {MCAP_RECORD_KEY: md.dump()})
        w.finish()
    path.rename(path.with_name(path.name + '.truncated'))
    tmp.rename(path)


def recover(directory: str | Path) -> RecoverReport:
    """Recover every file of a bag directory and rewrite its metadata.yaml.

    Raises BagFormatError when the directory holds no ``<name>_<i>.mcap`` file or a file is
    not MCAP at all.
    """
    directory = Path(directory)
    if not directory.is_dir():
        raise BagFormatError(f'{directory}: not a directory')
    files = bag_files(directory)
    if not files:
        raise BagFormatError(f'{directory}: no <name>_<i>.mcap files to recover')
    report = RecoverReport(directory)
    md = BagMetadata()
    topics: dict[str, TopicInfo] = {}
    for path in files:
        check_mcap_file(path)
        content = _read_finalised(path)
        status = 'ok'
        if content is None:
            content, status = _salvage(path), 'recovered'
        stats = FileStats(path.name)
        for m in sorted(content.messages, key=lambda m: m.log_time):
            stats.add(m.log_time)
            topic = content.channels[m.channel_id].topic
            md.counts[topic] = md.counts.get(topic, 0) + 1
        for c in content.channels.values():
            if c.topic not in topics:
                topics[c.topic] = topic_info(c, content.schemas.get(c.schema_id))
                md.counts.setdefault(c.topic, 0)
        md.files.append(stats)
        md.topics = list(topics.values())
        if status == 'recovered':
            _rewrite(path, content, md)
        report.files.append(FileOutcome(path.name, status, stats.message_count,
                                        content.error))
    md.write(directory)
    return report
