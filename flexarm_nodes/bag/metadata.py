"""rosbag2 bag metadata (version 9): ``metadata.yaml`` and the MCAP ``rosbag2`` record.

Layout written (every key rosbag2 Jazzy writes, QoS as a YAML list)::

    rosbag2_bagfile_information:
      version: 9
      storage_identifier: mcap
      duration: {nanoseconds: N}
      starting_time: {nanoseconds_since_epoch: N}
      message_count: N
      topics_with_message_count:
        - topic_metadata: {name, type, serialization_format: cdr,
                           offered_qos_profiles: [...], type_description_hash: RIHS01_...}
          message_count: N
      compression_format: ''
      compression_mode: ''
      relative_file_paths: [<name>_0.mcap, ...]
      files: [{path, starting_time, duration, message_count}, ...]
      custom_data: {}
      ros_distro: jazzy

Times are int64 nanoseconds; duration = last log_time − first log_time.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import yaml

from flexarm_nodes.bag.errors import BagFormatError
from flexarm_nodes.bag.interfaces import QosProfile, TopicInfo

VERSION = 9
TOP_KEY = 'rosbag2_bagfile_information'
METADATA_FILE = 'metadata.yaml'
MCAP_RECORD_NAME = 'rosbag2'
MCAP_RECORD_KEY = 'serialized_metadata'


@dataclass
class FileStats:
    """Per-file figures: relative path, first log time, duration, message count."""

    path: str
    starting_time: int = 0
    duration: int = 0
    message_count: int = 0

    def add(self, log_time: int) -> None:
        if self.message_count == 0:
            self.starting_time, self.duration = log_time, 0
        else:
            end = max(self.starting_time + self.duration, log_time)
            self.starting_time = min(self.starting_time, log_time)
            self.duration = end - self.starting_time
        self.message_count += 1


@dataclass
class BagMetadata:
    """Everything metadata.yaml holds. counts: topic name → message count."""

    topics: list[TopicInfo] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)
    files: list[FileStats] = field(default_factory=list)
    custom_data: dict[str, str] = field(default_factory=dict)
    ros_distro: str = 'jazzy'
    storage_identifier: str = 'mcap'
    compression_format: str = ''
    compression_mode: str = ''
    version: int = VERSION

    @property
    def message_count(self) -> int:
        return sum(f.message_count for f in self.files)

    @property
    def starting_time(self) -> int:
        used = [f for f in self.files if f.message_count]
        return min((f.starting_time for f in used), default=0)

    @property
    def duration(self) -> int:
        used = [f for f in self.files if f.message_count]
        if not used:
            return 0
        return max(f.starting_time + f.duration for f in used) - self.starting_time

    def topic(self, name: str) -> TopicInfo | None:
        return next((t for t in self.topics if t.name == name), None)

    def to_dict(self) -> dict:
        """The inner mapping (what the MCAP ``rosbag2`` record serialises)."""
        return {
            'version': self.version,
            'storage_identifier': self.storage_identifier,
            'duration': {'nanoseconds': int(self.duration)},
            'starting_time': {'nanoseconds_since_epoch': int(self.starting_time)},
            'message_count': int(self.message_count),
            'topics_with_message_count': [
                {'topic_metadata': {
                    'name': t.name,
                    'type': t.type,
                    'serialization_format': t.serialization_format,
                    'offered_qos_profiles': [q.to_dict() for q in t.offered_qos],
                    'type_description_hash': t.type_hash,
                }, 'message_count': int(self.counts.get(t.name, 0))}
                for t in self.topics],
            'compression_format': self.compression_format,
            'compression_mode': self.compression_mode,
            'relative_file_paths': [f.path for f in self.files],
            'files': [{'path': f.path,
                       'starting_time': {'nanoseconds_since_epoch': int(f.starting_time)},
                       'duration': {'nanoseconds': int(f.duration)},
                       'message_count': int(f.message_count)} for f in self.files],
            'custom_data': dict(self.custom_data),
            'ros_distro': self.ros_distro,
        }

    def dump(self) -> str:
        """YAML text of the inner mapping."""
        return yaml.safe_dump(self.to_dict(), sort_keys=False, default_flow_style=False)

    def write(self, directory: Path) -> Path:
        """Write ``metadata.yaml`` atomically (temp file + rename); returns its path."""
        path = Path(directory) / METADATA_FILE
        tmp = path.with_suffix('.yaml.tmp')
        tmp.write_text(yaml.safe_dump({TOP_KEY: self.to_dict()}, sort_keys=False,
                                      default_flow_style=False))
        tmp.replace(path)
        return path


def _get(d: dict, key: str, kind: type | tuple[type, ...], where: str):
    if not isinstance(d, dict) or key not in d:
        raise BagFormatError(f'{where}: missing key {key!r}')
    value = d[key]
    if not isinstance(value, kind) or (kind is int and isinstance(value, bool)):
        raise BagFormatError(f'{where}: {key} = {value!r} has the wrong type')
    return value


def _ns(d: dict, key: str, sub: str, where: str) -> int:
    return int(_get(_get(d, key, dict, where), sub, int, f'{where}.{key}'))


def _parse_qos(value, where: str) -> tuple[QosProfile, ...]:
    if value in (None, ''):
        return ()
    if isinstance(value, str):  # versions 4-8 store a YAML string
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError as err:
            raise BagFormatError(f'{where}: offered_qos_profiles is not YAML ({err})') from None
    if not isinstance(value, list):
        raise BagFormatError(f'{where}: offered_qos_profiles must be a list')
    try:
        return tuple(QosProfile.from_dict(q) for q in value)
    except BagFormatError as err:
        raise BagFormatError(f'{where}: {err}') from None


def parse_metadata(doc: object, where: str) -> BagMetadata:
    """BagMetadata from the loaded metadata.yaml document; BagFormatError names the key."""
    if not isinstance(doc, dict) or TOP_KEY not in doc:
        raise BagFormatError(f'{where}: no top-level key {TOP_KEY!r} (not a rosbag2 bag)')
    d = doc[TOP_KEY]
    if not isinstance(d, dict):
        raise BagFormatError(f'{where}: {TOP_KEY} is not a mapping')
    version = _get(d, 'version', int, where)
    if not 1 <= version <= VERSION:
        raise BagFormatError(f'{where}: version {version} not supported (1..{VERSION})')
    storage = _get(d, 'storage_identifier', str, where)
    if storage != 'mcap':
        raise BagFormatError(f'{where}: storage {storage!r} not supported (only mcap)')
    md = BagMetadata(version=version, storage_identifier=storage)
    for i, entry in enumerate(_get(d, 'topics_with_message_count', list, where)):
        w = f'{where}: topics_with_message_count[{i}]'
        tm = _get(entry, 'topic_metadata', dict, w)
        info = TopicInfo(
            name=_get(tm, 'name', str, w), type=_get(tm, 'type', str, w),
            serialization_format=_get(tm, 'serialization_format', str, w),
            offered_qos=_parse_qos(tm.get('offered_qos_profiles'), w),
            type_hash=str(tm.get('type_description_hash', '') or ''))
        md.topics.append(info)
        md.counts[info.name] = int(_get(entry, 'message_count', int, w))
    paths = _get(d, 'relative_file_paths', list, where)
    files = d.get('files') or []
    if not isinstance(files, list):
        raise BagFormatError(f'{where}: files must be a list')
    by_path = {}
    for i, f in enumerate(files):
        w = f'{where}: files[{i}]'
        by_path[_get(f, 'path', str, w)] = FileStats(
            f['path'], _ns(f, 'starting_time', 'nanoseconds_since_epoch', w),
            _ns(f, 'duration', 'nanoseconds', w), int(_get(f, 'message_count', int, w)))
    for p in paths:
        if not isinstance(p, str):
            raise BagFormatError(f'{where}: relative_file_paths entry {p!r} is not a string')
        md.files.append(by_path.get(p, FileStats(p)))
    if not files:  # old versions: only the totals
        if md.files:
            md.files[0].message_count = int(_get(d, 'message_count', int, where))
            md.files[0].starting_time = _ns(d, 'starting_time', 'nanoseconds_since_epoch',
                                            where)
            md.files[0].duration = _ns(d, 'duration', 'nanoseconds', where)
    md.custom_data = dict(d.get('custom_data') or {})
    md.ros_distro = str(d.get('ros_distro', '') or '')
    md.compression_format = str(d.get('compression_format', '') or '')
    md.compression_mode = str(d.get('compression_mode', '') or '')
    if md.compression_mode and md.compression_mode.lower() != 'none':
        raise BagFormatError(
            f'{where}: compression_mode {md.compression_mode!r} not supported (use chunk '
            'compression)')
    return md


def read_metadata(directory: Path) -> BagMetadata:
    """Load and validate ``<directory>/metadata.yaml``; BagFormatError on any problem."""
    path = Path(directory) / METADATA_FILE
    if not path.is_file():
        raise BagFormatError(f'{directory}: no {METADATA_FILE} (not a rosbag2 bag directory; '
                             f'`flexarm bag recover {directory}` rebuilds it after a crash)')
    try:
        doc = yaml.safe_load(path.read_text())
    except (yaml.YAMLError, UnicodeDecodeError) as err:
        first = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise BagFormatError(f'{path}: not valid YAML ({first})') from None
    return parse_metadata(doc, str(path))
