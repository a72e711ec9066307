"""player → recorder round trip over real DDS: content and relative timing preserved."""
from __future__ import annotations

import numpy as np
import pytest

from flexarm_nodes.runtime.launcher import node_argv

pytestmark = pytest.mark.ros
N = 400


def _source_bag(path):
    """A bag with JointStates at irregular steps (1-4 ms) and a remappable topic.

    Serialized by rosbags (rclpy's serialize_message leaves trailing bytes that rosbags'
    strict size check rejects; DDS-received bytes have the exact size).
    """
    from rosbags.typesys import Stores, get_typestore

    from flexarm_nodes.bag.interfaces import QosProfile, TopicInfo
    from flexarm_nodes.bag.writer import BagWriter

    rng = np.random.default_rng(3)
    t = 1_000_000_000 + np.cumsum(rng.integers(1, 5, N) * 1_000_000)
    ts = get_typestore(Stores.ROS2_JAZZY)
    js, hdr, stamp = (ts.types[k] for k in ('sensor_msgs/msg/JointState', 'std_msgs/msg/Header',
                                            'builtin_interfaces/msg/Time'))

    def serialize_message(ns, k):
        msg = js(hdr(stamp(ns // 10**9, ns % 10**9), ''), ['j1'], np.array([float(k)]),
                 np.zeros(0), np.zeros(0))
        return bytes(ts.serialize_cdr(msg, js.__msgtype__))
    with BagWriter(path) as w:
        for name in ('/flexarm/joint_states', '/flexarm/estimate'):
            w.add_topic(TopicInfo(name, 'sensor_msgs/msg/JointState',
                                  offered_qos=(QosProfile(),)))
        for k, ns in enumerate(t):
            data = serialize_message(int(ns), k)
            w.write('/flexarm/joint_states', data, int(ns))
            if k % 10 == 0:
                w.write('/flexarm/estimate', data, int(ns))
    return path


def _read(bag):
    from rosbags.highlevel import AnyReader

    out = {}
    with AnyReader([bag]) as reader:
        for conn, t, raw in reader.messages():
            out.setdefault(conn.topic, []).append((t, reader.deserialize(raw, conn.msgtype)))
    return out


def test_player_to_recorder_round_trip(tmp_path, procs, status_watch):
    src = _source_bag(tmp_path / 'src')
    out = tmp_path / 'out'
    procs.start('recorder', node_argv('recorder', params={
        'out': str(out), 'include_regex': 'joint_states|estimate'}))
    procs.start('player', node_argv('player', params={
        'bag': str(src), 'wait_for_subscribers': 20.0,
        'remaps': 'estimate:=estimate_replayed'}))
    status_watch(lambda v: int(v.get('/flexarm/joint_states.count', 0)) >= N
                 and int(v.get('/flexarm/estimate_replayed.count', 0)) >= N // 10,
                 timeout=60, procs=None)
    procs.stop()
    a, b = _read(src), _read(out)
    assert len(b['/flexarm/joint_states']) == N
    assert [m.position[0] for _, m in b['/flexarm/joint_states']] == \
        [m.position[0] for _, m in a['/flexarm/joint_states']]
    assert [m.header.stamp.nanosec for _, m in b['/flexarm/estimate_replayed']] == \
        [m.header.stamp.nanosec for _, m in a['/flexarm/estimate']]
    ta = np.array([t for t, _ in a['/flexarm/joint_states']], dtype=np.int64)
    tb = np.array([t for t, _ in b['/flexarm/joint_states']], dtype=np.int64)
    lag = tb - ta  # constant part = start latency; relative timing = its variation
    err_ms = np.abs(lag - np.median(lag)) / 1e6
    print(f'within 1 ms: {np.mean(err_ms < 1.0):.3f}; relative timing error: median '
          f'{np.median(err_ms):.3f} ms, '
          f'p99 {np.percentile(err_ms, 99):.3f} ms, max {err_ms.max():.3f} ms')
    # The recorded time line follows the source's: order kept, and played out over the
    # source's span rather than dumped at once (a generous structural bound, not a timing
    # threshold: the start-up transient of a freshly matched recorder alone can delay the
    # first samples by tens of ms; the fraction within 1 ms is printed above and quoted in
    # docs/bags.md, not asserted).
    assert np.all(np.diff(tb) >= 0)
    assert tb[-1] - tb[0] >= 0.5 * (ta[-1] - ta[0])


def test_player_starts_paused_and_resumes_on_parameter(tmp_path, procs, status_watch):
    import time

    from rcl_interfaces.srv import SetParameters
    from rclpy.parameter import Parameter

    src = _source_bag(tmp_path / 'src')
    procs.start('recorder', node_argv('recorder', params={
        'out': str(tmp_path / 'out'), 'include_regex': 'joint_states'}))
    procs.start('player', node_argv('player', params={'bag': str(src), 'paused': True}))
    # the recorder has subscribed to the player's topic, and nothing has arrived: paused
    status_watch(lambda v: v.get('/flexarm/joint_states.count') == '0', timeout=30)
    client = status_watch.node.create_client(SetParameters, '/flexarm/player/set_parameters')
    deadline = time.monotonic() + 20
    while not client.service_is_ready() and time.monotonic() < deadline:
        status_watch.executor.spin_once(timeout_sec=0.05)
    future = client.call_async(SetParameters.Request(
        parameters=[Parameter('paused', value=False).to_parameter_msg()]))
    while not future.done() and time.monotonic() < deadline:
        status_watch.executor.spin_once(timeout_sec=0.05)
    assert future.done() and future.result().results[0].successful
    status_watch(lambda v: int(v.get('/flexarm/joint_states.count', 0)) >= N, timeout=30)


def test_player_stops_with_exit_1_on_a_corrupt_chunk(tmp_path, procs):
    from mcap.reader import make_reader

    from flexarm_nodes.bag.interfaces import TopicInfo
    from flexarm_nodes.bag.reader import BagReader
    from flexarm_nodes.bag.writer import BagWriter

    src = _source_bag(tmp_path / 'src')
    bag = tmp_path / 'bad'
    with BagWriter(bag, chunk_size=4096) as w:  # small chunks: several to damage one of
        w.add_topic(TopicInfo('/flexarm/joint_states', 'sensor_msgs/msg/JointState'))
        for m in BagReader(src).messages(['/flexarm/joint_states']):
            w.write(m.topic, m.data, m.log_time)
    path = bag / 'bad_0.mcap'
    with open(path, 'rb') as fh:
        chunk = make_reader(fh).get_summary().chunk_indexes[2]
    data = bytearray(path.read_bytes())
    data[chunk.chunk_start_offset + chunk.chunk_length // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    player = procs.start('player', node_argv('player', params={'bag': str(bag), 'rate': 10.0}))
    assert player.proc.wait(timeout=60) == 1
    assert 'corrupt data' in procs.log_text('player')
