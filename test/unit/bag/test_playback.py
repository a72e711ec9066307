"""Playback schedule: rate scaling, start offset, pause/resume, loop; remaps."""
from __future__ import annotations

import pytest

from flexarm_nodes.bag.interfaces import BagMessage
from flexarm_nodes.bag.playback import Playback, parse_remaps, remap_name
from flexarm_nodes.errors import ConfigError

MS = 1_000_000


def _msgs(times_ms):
    items = [BagMessage('/a', t * MS, t * MS, b'') for t in times_ms]
    return lambda: iter(items)


def _drain(pb, until_ms, step_ms=1):
    out = []
    for w in range(0, until_ms + 1, step_ms):
        out += [(w, m.log_time // MS, bag_t // MS) for m, bag_t in pb.pop_due(w * MS)]
    return out


def test_rate_scales_the_recorded_spacing():
    pb = Playback(_msgs([100, 110, 130]), rate=2.0)
    pb.start(0)
    assert [w for w, _, _ in _drain(pb, 50)] == [0, 5, 15]
    assert pb.finished


def test_start_offset_skips_the_beginning():
    pb = Playback(_msgs([100, 110, 130]), start_offset_ns=15 * MS)
    pb.start(0)
    assert _drain(pb, 50) == [(15, 130, 130)]  # timing kept from the offset point


def test_pause_shifts_the_schedule_by_the_paused_span():
    pb = Playback(_msgs([0, 10, 20]))
    pb.start(0)
    assert _drain(pb, 5) == [(0, 0, 0)]
    pb.pause(5 * MS)
    assert pb.pop_due(100 * MS) == []
    pb.resume(100 * MS)  # paused for 95 ms
    assert pb.due_wall_ns() == 105 * MS
    assert [w for w, _, _ in _drain(pb, 200)] == [105, 115]


def test_loop_repeats_with_one_period_of_spacing():
    pb = Playback(_msgs([0, 10, 20]), loop=True)
    pb.start(0)
    got = _drain(pb, 65)
    assert [(w, bag_t) for w, _, bag_t in got] == [(0, 0), (10, 10), (20, 20), (30, 30),
                                                    (40, 40), (50, 50), (60, 60)]
    assert not pb.finished


def test_bad_rate_and_offset_are_rejected():
    with pytest.raises(ConfigError, match='rate'):
        Playback(_msgs([0]), rate=0.0)
    with pytest.raises(ConfigError, match='start offset'):
        Playback(_msgs([0]), start_offset_ns=-1)


def test_remaps():
    r = parse_remaps(['estimate:=estimate_old', '/flexarm/goal:=/other/goal'])
    assert remap_name('/flexarm/estimate', r) == '/flexarm/estimate_old'
    assert remap_name('/flexarm/goal', r) == '/other/goal'
    assert remap_name('/flexarm/strain', r) == '/flexarm/strain'
    with pytest.raises(ConfigError, match='FROM:=TO'):
        parse_remaps(['x'])


def test_empty_stream_is_finished():
    pb = Playback(_msgs([]), loop=True)
    pb.start(0)
    assert pb.finished and pb.pop_due(10**9) == []


def test_single_message_loop_does_not_spin_forever():
    pb = Playback(_msgs([5]), loop=True)
    pb.start(0)
    assert len(pb.pop_due(10**9)) == 1 and pb.finished


def test_prefetch_yields_everything_and_reraises():
    from flexarm_nodes.bag.playback import prefetch

    assert list(prefetch(range(1000), maxsize=7)) == list(range(1000))

    def broken():
        yield 1
        raise ValueError('bad chunk')

    it = prefetch(broken())
    assert next(it) == 1
    with pytest.raises(ValueError, match='bad chunk'):
        next(it)
