"""Decode a bag's flexarm topics into Series (rclpy.serialization), for report/identify.

Time base: the messages' header stamps (the time of the measurement each was computed from:
sim time, whatever the machine's load did to the receive times), in seconds. A stream whose
stamps are all zero, and the status arrays (whose stamps come from each node's own clock),
are placed on the joint_states time base by interpolating their log times over the
joint_states (log time, stamp) pairs; without joint_states stamps every stream uses log
times.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from flexarm_nodes.bag.reader import BagReader
from flexarm_nodes.metrics.series import Series


@dataclass
class RunData:
    """Decoded streams of one run; missing topics are None / empty."""

    joints: Series | None = None         # <joint>.position / .velocity / .effort
    strain: Series | None = None         # gauge names, µε
    velocity_reference: Series | None = None
    pzt_voltage: Series | None = None
    tip_accel: Series | None = None      # tip_accel.x/.y/.z, specific force [m/s²]
    status: list[tuple[float, list]] = field(default_factory=list)  # (t, [StatusEntry])
    topics: dict[str, int] = field(default_factory=dict)
    time_base: str = 'header stamps'     # or 'receive time' (no usable stamps)


def _suffix(name: str, key: str) -> bool:
    return name == key or name.endswith('/' + key)


def load_run(path: str | Path) -> RunData:
    """Read the flexarm streams of a bag (any namespace). Raises BagError for bad bags."""
    from rclpy.serialization import deserialize_message

    from flexarm_msgs_py.convert import read_status
    from flexarm_msgs_py.topics import topic
    from flexarm_nodes.nodes.bag_qos import message_class

    reader = BagReader(path)
    keys = ('joint_states', 'strain', 'velocity_reference', 'pzt_voltage', 'tip_accel',
            'status')
    chosen = {}
    for info in reader.topics:
        for key in keys:
            if _suffix(info.name, topic(key).name) and info.type == topic(key).type and \
                    key not in chosen:
                chosen[key] = info.name
    rows: dict[str, tuple[list, list, tuple]] = {k: ([], [], ()) for k in keys}
    log_times: dict[str, list[float]] = {k: [] for k in keys}
    status_log: list[float] = []
    classes = {k: message_class(topic(k).type) for k in chosen}
    by_name = {v: k for k, v in chosen.items()}
    run = RunData(topics=dict(reader.metadata.counts))
    for m in reader.messages(list(chosen.values())):
        key = by_name[m.topic]
        msg = deserialize_message(m.data, classes[key])
        t = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if key == 'status':
            status_log.append(m.log_time / 1e9)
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
        elif key == 'tip_accel':
            a = msg.linear_acceleration
            cols, row = ('tip_accel.x', 'tip_accel.y', 'tip_accel.z'), [a.x, a.y, a.z]
        else:
            cols, row = tuple(msg.name), list(msg.effort)
        if not names:
            names = cols
            rows[key] = (ts, vals, names)
        if cols == names:
            ts.append(t)
            log_times[key].append(m.log_time / 1e9)
            vals.append(row)
    stamped = {k for k in rows if any(rows[k][0])}
    if 'joint_states' not in stamped:  # no sim-time reference: receive times throughout
        run.time_base = 'receive time'
        stamped = set()
    for key in rows:
        if key not in stamped and key != 'status' and log_times[key]:
            ts = to_stamp_time(log_times[key], log_times['joint_states'],
                               rows['joint_states'][0]).tolist() if stamped \
                else log_times[key]
            rows[key] = (ts, rows[key][1], rows[key][2])
    if run.status:
        if stamped:
            run.status = [(float(t), e) for t, (_s, e) in
                          zip(to_stamp_time(status_log, log_times['joint_states'],
                                            rows['joint_states'][0]), run.status)]
        else:
            run.status = [(t, e) for t, (_s, e) in zip(status_log, run.status)]
    for key in ('joint_states', 'strain', 'velocity_reference', 'pzt_voltage', 'tip_accel'):
        ts, vals, names = rows[key]
        if ts:
            setattr(run, 'joints' if key == 'joint_states' else key,
                    Series.from_rows(ts, vals, names))
    return run


def to_stamp_time(log_t, ref_log_t, ref_stamp_t) -> np.ndarray:
    """Log times `log_t` [s] mapped onto a reference stream's stamp time base: linear
    interpolation over its (log time, stamp) pairs, constant offset beyond their ends."""
    x = np.asarray(ref_log_t, dtype=float)
    y = np.asarray(ref_stamp_t, dtype=float)
    q = np.asarray(log_t, dtype=float)
    order = np.argsort(x, kind='stable')
    x, y = x[order], y[order]
    out = np.interp(q, x, y)
    out = np.where(q < x[0], y[0] + (q - x[0]), out)
    return np.where(q > x[-1], y[-1] + (q - x[-1]), out)
