"""Decode a bag's flexarm topics into Series (rclpy.serialization), for report/identify."""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from flexarm_nodes.bag.reader import BagReader
from flexarm_nodes.metrics.series import Series


@dataclass
class RunData:
    """Decoded streams of one run; missing topics are None / empty."""

    joints: Series | None = None         # <joint>.position / .velocity / .effort
    strain: Series | None = None         # gauge names, µε
    velocity_reference: Series | None = None
    pzt_voltage: Series | None = None
    status: list[tuple[float, list]] = field(default_factory=list)  # (t, [StatusEntry])
    topics: dict[str, int] = field(default_factory=dict)


def _suffix(name: str, key: str) -> bool:
    return name == key or name.endswith('/' + key)


def load_run(path: str | Path) -> RunData:
    """Read the flexarm streams of a bag (any namespace). Raises BagError for bad bags."""
    from rclpy.serialization import deserialize_message

    from flexarm_msgs_py.convert import read_status
    from flexarm_msgs_py.topics import topic
    from flexarm_nodes.nodes.bag_qos import message_class

    reader = BagReader(path)
    keys = ('joint_states', 'strain', 'velocity_reference', 'pzt_voltage', 'status')
    chosen = {}
    for info in reader.topics:
        for key in keys:
            if _suffix(info.name, topic(key).name) and info.type == topic(key).type and \
                    key not in chosen:
                chosen[key] = info.name
    rows: dict[str, tuple[list, list, tuple]] = {k: ([], [], ()) for k in keys}
    classes = {k: message_class(topic(k).type) for k in chosen}
    by_name = {v: k for k, v in chosen.items()}
    run = RunData(topics=dict(reader.metadata.counts))
    for m in reader.messages(list(chosen.values())):
        key = by_name[m.topic]
        msg = deserialize_message(m.data, classes[key])
        t = m.log_time / 1e9
        if key == 'status':
            run.status.append((t, read_status(msg)))
            continue
        ts, vals, names = rows[key]
        if key == 'joint_states':
            cols = tuple(f'{j}.{f}' for f in ('position', 'velocity', 'effort')
                         for j in msg.name)
            row = list(msg.position) + list(msg.velocity) + list(msg.effort)
        elif key == 'strain':
            cols, row = tuple(msg.name), list(msg.position)
        elif key == 'velocity_reference':
            cols, row = tuple(msg.name), list(msg.velocity)
        else:
            cols, row = tuple(msg.name), list(msg.effort)
        if not names:
            names = cols
            rows[key] = (ts, vals, names)
        if cols == names:
            ts.append(t)
            vals.append(row)
    for key in ('joint_states', 'strain', 'velocity_reference', 'pzt_voltage'):
        ts, vals, names = rows[key]
        if ts:
            setattr(run, 'joints' if key == 'joint_states' else key,
                    Series.from_rows(ts, vals, names))
    return run
