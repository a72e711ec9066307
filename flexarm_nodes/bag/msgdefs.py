"""ros2msg schema text and RIHS01 type hashes, from the installed share folders.

Schema data (what rosbag2_storage_mcap stores, encoding ``ros2msg``): the type's ``.msg`` text,
then every nested type once, depth first in sorted order, each preceded by a line of 80 ``=``
and ``MSG: pkg/Type`` (the name as the referring .msg spells it)::

    <text of pkg/msg/Type.msg>
    ================================================================================
    MSG: std_msgs/Header
    <text of std_msgs/msg/Header.msg>
    ...

Type hash (REP 2011, ``RIHS01_`` + sha256 hex): sha256 of the JSON of the type description
(``type_name`` and per field ``name`` and ``type`` — default values excluded) together with
every referenced description sorted by name, ``json.dumps`` with separators ``(', ', ': ')``.
The description comes from the ``<Type>.json`` that rosidl installs beside the ``.msg``; the
computed hash is checked against the one stored there. The recorder prefers the hash the
publisher announces (rclpy ``TopicEndpointInfo.topic_type_hash``) and falls back to this.

Packages are found with ament_index; the interpreter prefix is added to AMENT_PREFIX_PATH
first (pip-installed ROS keeps its share folders there).
"""
from __future__ import annotations

import functools
import hashlib
import json
import re
from pathlib import Path

from flexarm_nodes.bag.errors import MessageDefinitionError
from flexarm_nodes.runtime.env import apply_ros_defaults

SEPARATOR = '=' * 80
PRIMITIVES = frozenset({
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring'})
_TYPE_RE = re.compile(r'^([A-Za-z][A-Za-z0-9_]*)/(?:(msg|srv|action)/)?([A-Za-z][A-Za-z0-9_]*)$')


def split_type(type_name: str) -> tuple[str, str, str]:
    """('pkg', 'msg', 'Type') from 'pkg/msg/Type' or 'pkg/Type'; MessageDefinitionError else."""
    m = _TYPE_RE.match(type_name)
    if not m:
        raise MessageDefinitionError(
            f'message type {type_name!r} is not of the form pkg/msg/Type')
    return m.group(1), m.group(2) or 'msg', m.group(3)


def _share_dir(package: str) -> Path:
    apply_ros_defaults()
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory

    try:
        return Path(get_package_share_directory(package))
    except PackageNotFoundError:
        raise MessageDefinitionError(
            f'package {package!r} not found on AMENT_PREFIX_PATH') from None


def _interface_file(type_name: str, suffix: str) -> Path:
    pkg, ns, name = split_type(type_name)
    path = _share_dir(pkg) / ns / f'{name}{suffix}'
    if not path.is_file():
        raise MessageDefinitionError(f'{type_name}: no {path}')
    return path


@functools.lru_cache(maxsize=256)
def msg_text(type_name: str) -> str:
    """The raw .msg text of one type."""
    return _interface_file(type_name, '.msg').read_text()


def dependencies(text: str, package: str) -> list[str]:
    """Nested (non-primitive) field types of a .msg text, as spelled, sorted, unique.

    A bare ``Type`` means ``package/Type``; array suffixes and string bounds are ignored.
    """
    found: set[str] = set()
    for raw in text.splitlines():
        line = raw.split('#', 1)[0].strip()
        if not line:
            continue
        ftype = line.split()[0]
        ftype = ftype.split('[', 1)[0].split('<=', 1)[0]
        if ftype in PRIMITIVES or not ftype:
            continue
        found.add(ftype if '/' in ftype else f'{package}/{ftype}')
    return sorted(found)


@functools.lru_cache(maxsize=256)
def message_definition(type_name: str) -> str:
    """Full ros2msg schema text (see module docstring). Raises MessageDefinitionError."""
    seen: set[str] = set()

    def append(name: str, depth: int) -> str:
        if depth > 50:
            raise MessageDefinitionError(f'{type_name}: nesting deeper than 50 levels')
        pkg, _, _ = split_type(name)
        text = msg_text(name)
        out = text
        for dep in dependencies(text, pkg):
            if dep not in seen:
                seen.add(dep)
                out += f'\n{SEPARATOR}\nMSG: {dep}\n' + append(dep, depth + 1)
        return out

    return append(type_name, 0)


def _hashable(desc: dict) -> dict:
    return {'type_name': desc['type_name'],
            'fields': [{'name': f['name'], 'type': f['type']} for f in desc['fields']]}


def rihs01(type_description: dict) -> str:
    """RIHS01 hash of a TypeDescription mapping (type_description + referenced ones)."""
    data = {
        'type_description': _hashable(type_description['type_description']),
        'referenced_type_descriptions': [
            _hashable(t) for t in sorted(type_description['referenced_type_descriptions'],
                                         key=lambda t: t['type_name'])],
    }
    text = json.dumps(data, skipkeys=False, ensure_ascii=True, indent=None,
                      separators=(', ', ': '), sort_keys=False)
    return 'RIHS01_' + hashlib.sha256(text.encode('utf-8')).hexdigest()


@functools.lru_cache(maxsize=256)
def type_hash(type_name: str) -> str:
    """RIHS01 hash of an installed message type, computed and checked against rosidl's."""
    pkg, ns, name = split_type(type_name)
    path = _interface_file(f'{pkg}/{ns}/{name}', '.json')
    try:
        doc = json.loads(path.read_text())
        computed = rihs01(doc['type_description_msg'])
    except (ValueError, KeyError, TypeError) as err:
        raise MessageDefinitionError(f'{path}: unreadable type description ({err})') from None
    stored = [h['hash_string'] for h in doc.get('type_hashes', ())
              if h.get('type_name') == f'{pkg}/{ns}/{name}']
    if stored and stored[0] != computed:
        raise MessageDefinitionError(
            f'{type_name}: computed type hash {computed} differs from installed {stored[0]}')
    return computed
