"""Read flexarm/rosbag2 MCAP bags back (CRC-checked), and summarise them (``bag info``)."""
from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from mcap.exceptions import McapError
from mcap.reader import make_reader

from flexarm_nodes.bag.errors import BagCorruptError, BagFormatError
from flexarm_nodes.bag.interfaces import BagMessage, TopicInfo
from flexarm_nodes.bag.metadata import METADATA_FILE, BagMetadata, read_metadata

MCAP_MAGIC = b'\x89MCAP0\r\n'


def resolve_bag_dir(path: str | Path) -> Path:
    """The bag directory for `path` (a bag directory, or one of its .mcap files)."""
    p = Path(path)
    if not p.exists():
        raise BagFormatError(f'{p}: no such file or directory')
    if p.is_file():
        if (p.parent / METADATA_FILE).is_file():
            return p.parent
        raise BagFormatError(f'{p}: a file, not a bag directory with {METADATA_FILE}')
    return p


def _describe(err: BaseException) -> str:
    text = str(err).splitlines()[0] if str(err) else ''
    return f'{type(err).__name__}: {text}' if text else type(err).__name__


def check_mcap_file(path: Path) -> None:
    """Raise BagFormatError unless `path` starts with the MCAP magic."""
    try:
        with open(path, 'rb') as fh:
            head = fh.read(len(MCAP_MAGIC))
    except OSError as err:
        raise BagFormatError(f'{path}: cannot read ({err.strerror})') from None
    if head != MCAP_MAGIC:
        raise BagFormatError(f'{path}: not an MCAP file (bad magic {head[:8]!r})')


class BagReader:
    """Read a bag directory; a context manager.

    Opening validates metadata.yaml and every listed file (MCAP magic, ``ros2`` profile,
    summary present); BagFormatError or BagCorruptError say what is wrong. Iterating
    :meth:`messages` checks every chunk CRC and raises BagCorruptError on a mismatch.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = resolve_bag_dir(path)
        self.metadata: BagMetadata = read_metadata(self.path)
        self.files = [self.path / Path(f.path).name for f in self.metadata.files]
        missing = [str(f) for f in self.files if not f.is_file()]
        if missing:
            raise BagFormatError(f'{self.path}: files listed in {METADATA_FILE} are missing: '
                                 + ', '.join(missing))
        self.definitions: dict[str, str] = {}
        self.summary_counts: dict[str, int] = {}
        for f in self.files:
            self._scan_summary(f)

    def _scan_summary(self, path: Path) -> None:
        check_mcap_file(path)
        try:
            with open(path, 'rb') as fh:
                reader = make_reader(fh, validate_crcs=True)
                header = reader.get_header()
                summary = reader.get_summary()
        except (McapError, ValueError, OSError, EOFError) as err:
            raise BagCorruptError(f'{path}: unreadable ({_describe(err)})') from None
        except Exception as err:  # the mcap library raises assorted errors on garbage
            raise BagCorruptError(f'{path}: unreadable ({_describe(err)})') from None
        if header.profile != 'ros2':
            raise BagFormatError(f'{path}: MCAP profile {header.profile!r}, expected ros2')
        if summary is None:
            raise BagCorruptError(f'{path}: no summary (not finalised; run `flexarm bag '
                                  f'recover {self.path}`)')
        for schema in summary.schemas.values():
            if schema.encoding != 'ros2msg':
                raise BagFormatError(f'{path}: schema {schema.name!r} has encoding '
                                     f'{schema.encoding!r}, expected ros2msg')
            self.definitions.setdefault(schema.name, schema.data.decode('utf-8', 'replace'))
        if summary.statistics is not None:
            for cid, n in summary.statistics.channel_message_counts.items():
                topic = summary.channels[cid].topic
                self.summary_counts[topic] = self.summary_counts.get(topic, 0) + n

    @property
    def topics(self) -> list[TopicInfo]:
        return list(self.metadata.topics)

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """Messages in log-time order (file by file). BagCorruptError on a bad chunk."""
        wanted = None if topics is None else set(topics)
        for path in self.files:
            try:
                with open(path, 'rb') as fh:
                    reader = make_reader(fh, validate_crcs=True)
                    it = reader.iter_messages(topics=None if wanted is None else list(wanted),
                                              log_time_order=True)
                    for _schema, channel, msg in it:
                        yield BagMessage(channel.topic, msg.log_time, msg.publish_time,
                                         msg.data, msg.sequence)
            except BagCorruptError:
                raise
            except GeneratorExit:
                raise
            except Exception as err:  # CRC, zstd, truncation, struct errors
                raise BagCorruptError(f'{path}: corrupt data ({_describe(err)})') from None

    def verify(self) -> dict[str, int]:
        """Read every message (checking CRCs); returns counts per topic.

        Raises BagCorruptError when a chunk is bad or the counts differ from metadata.yaml.
        """
        counts = {t.name: 0 for t in self.metadata.topics}
        for m in self.messages():
            counts[m.topic] = counts.get(m.topic, 0) + 1
        if counts != {k: v for k, v in self.metadata.counts.items()}:
            diff = {k: (self.metadata.counts.get(k), counts.get(k))
                    for k in set(counts) | set(self.metadata.counts)
                    if counts.get(k) != self.metadata.counts.get(k)}
            raise BagCorruptError(f'{self.path}: message counts differ from {METADATA_FILE} '
                                  f'(topic: (metadata, found)) {diff}')
        return counts

    def __enter__(self) -> BagReader:
        return self

    def __exit__(self, *exc) -> None:
        pass


@dataclass(frozen=True)
class TopicSummary:
    name: str
    type: str
    count: int
    rate_hz: float
    qos: str


@dataclass(frozen=True)
class BagInfo:
    """What ``flexarm bag info`` prints."""

    path: Path
    files: tuple[tuple[str, int, int], ...]  # (relative path, bytes, messages)
    start_ns: int
    duration_ns: int
    message_count: int
    topics: tuple[TopicSummary, ...]

    @property
    def size_bytes(self) -> int:
        return sum(f[1] for f in self.files)

    def text(self) -> str:
        """A human-readable table."""
        lines = [f'bag:        {self.path}',
                 f'files:      {len(self.files)} ({self.size_bytes / 1e6:.3f} MB)',
                 f'start:      {self.start_ns / 1e9:.9f} s',
                 f'duration:   {self.duration_ns / 1e9:.3f} s',
                 f'messages:   {self.message_count}',
                 f'{"topic":34s} {"type":36s} {"count":>8s} {"rate Hz":>9s}  qos']
        for t in self.topics:
            lines.append(f'{t.name:34s} {t.type:36s} {t.count:8d} {t.rate_hz:9.2f}  {t.qos}')
        for rel, size, n in self.files:
            lines.append(f'  file {rel}: {size} bytes, {n} messages')
        return '\n'.join(lines)


def _qos_text(info: TopicInfo) -> str:
    if not info.offered_qos:
        return '-'
    q = info.offered_qos[0]
    return f'{q.reliability}/{q.durability}/{q.history}:{q.depth}'


def bag_info(path: str | Path, scan: bool = True) -> BagInfo:
    """Summarise a bag from metadata.yaml and the MCAP summaries.

    Rates: with `scan`, (n − 1) / (last − first log time) per topic from one pass over the
    messages (which also checks every chunk CRC); without, n over the bag's duration.
    """
    reader = BagReader(path)
    md = reader.metadata
    span: dict[str, tuple[int, int]] = {}
    if scan:
        for m in reader.messages():
            a, b = span.get(m.topic, (m.log_time, m.log_time))
            span[m.topic] = (min(a, m.log_time), max(b, m.log_time))
    topics = []
    for t in md.topics:
        n = md.counts.get(t.name, 0)
        first, last = span.get(t.name, (md.starting_time, md.starting_time + md.duration))
        dur_s = (last - first) / 1e9
        rate = (n - 1) / dur_s if n > 1 and dur_s > 0 else 0.0
        topics.append(TopicSummary(t.name, t.type, n, rate, _qos_text(t)))
    files = tuple((f.path, (reader.path / f.path).stat().st_size, f.message_count)
                  for f in md.files)
    return BagInfo(reader.path, files, md.starting_time, md.duration, md.message_count,
                   tuple(topics))
