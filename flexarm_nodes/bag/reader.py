"""Read flexarm/rosbag2 MCAP bags back (CRC-checked), and summarise them (``bag info``).

A bag is a rosbag2 directory (metadata.yaml + MCAP files) or a bare ``.mcap`` file of the
``ros2`` profile, whose metadata is reconstructed from its summary (:mod:`.bare_mcap`).
"""
from __future__ import annotations

from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from pathlib import Path

from mcap.exceptions import McapError
from mcap.reader import make_reader

from flexarm_nodes.bag.bare_mcap import metadata_from_summary
from flexarm_nodes.bag.errors import BagCorruptError, BagFormatError
from flexarm_nodes.bag.interfaces import BagMessage, TopicInfo
from flexarm_nodes.bag.metadata import METADATA_FILE, BagMetadata, read_metadata

MCAP_MAGIC = b'\x89MCAP0\r\n'


def resolve_bag(path: str | Path) -> tuple[Path, Path | None]:
    """(bag directory, bare file) for `path`.

    A directory, or a file inside a directory with metadata.yaml, is that bag directory
    (bare file None); any other file is a bare MCAP file (its directory, the file).
    """
    p = Path(path)
    if not p.exists():
        raise BagFormatError(f'{p}: no such file or directory')
    if p.is_file():
        if (p.parent / METADATA_FILE).is_file():
            return p.parent, None
        return p.parent, p
    return p, None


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
    """Read a bag directory or a bare ``.mcap`` file; a context manager.

    Opening validates metadata.yaml and every listed file (MCAP magic, ``ros2`` profile,
    summary present); BagFormatError or BagCorruptError say what is wrong. For a bare file
    (:attr:`bare` set) :attr:`metadata` is reconstructed from the file's summary. Iterating
    :meth:`messages` checks every chunk CRC and raises BagCorruptError on a mismatch.
    """

    def __init__(self, path: str | Path) -> None:
        self.path, self.bare = resolve_bag(path)
        if self.bare is not None:
            self.files = [self.bare]
            self.definitions: dict[str, str] = {}
            self.summary_counts: dict[str, int] = {}
            summary = self._scan_summary(self.bare)
            self.metadata: BagMetadata = metadata_from_summary(
                self.bare, summary, lambda: self._log_times(self.bare))
            return
        self.metadata = read_metadata(self.path)
        self.files = [self.path / Path(f.path).name for f in self.metadata.files]
        missing = [str(f) for f in self.files if not f.is_file()]
        if missing:
            raise BagFormatError(f'{self.path}: files listed in {METADATA_FILE} are missing: '
                                 + ', '.join(missing))
        self.definitions = {}
        self.summary_counts = {}
        for f in self.files:
            self._scan_summary(f)

    @staticmethod
    def _log_times(path: Path) -> Iterator[tuple[int, int]]:
        """(channel id, log time) of every message of `path` (BagCorruptError if bad)."""
        try:
            with open(path, 'rb') as fh:
                for _s, channel, msg in make_reader(fh, validate_crcs=True).iter_messages(
                        log_time_order=False):
                    yield channel.id, msg.log_time
        except Exception as err:  # CRC, zstd, truncation, struct errors
            raise BagCorruptError(f'{path}: corrupt data ({_describe(err)})') from None

    def _scan_summary(self, path: Path):
        """Check `path`'s header, profile and schemas; returns its MCAP summary."""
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
            if self.bare is not None:
                raise BagCorruptError(f'{path}: no summary (not finalised; a bare file cannot '
                                      'be recovered: put it in a directory as <name>_0.mcap '
                                      'and run `flexarm bag recover DIR`)')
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
        return summary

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
    bare: bool = False  # a bare .mcap file: metadata reconstructed from its summary

    @property
    def size_bytes(self) -> int:
        return sum(f[1] for f in self.files)

    def text(self) -> str:
        """A human-readable table."""
        lines = [f'bag:        {self.path}'
                 + (' (bare MCAP file: metadata from its summary)' if self.bare else ''),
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
    return BagInfo(reader.bare or reader.path, files, md.starting_time, md.duration,
                   md.message_count, tuple(topics), reader.bare is not None)
