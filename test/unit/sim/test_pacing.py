"""Real-time pacing, rate gates and the real-time factor with injected wall times."""
import math

import pytest

from flexarm_nodes.sim.pacing import RateGate, RealtimePacer, RtfMeter


def test_pacer_catches_up_by_steps():
    p = RealtimePacer(period=0.002, start=100.0, max_catchup=20)
    assert p.due(100.0) == 0
    assert p.due(100.0021) == 1
    p.advanced(1)
    assert p.due(100.0101) == 4  # five periods elapsed, one done
    p.advanced(4)
    assert p.overruns == 0


def test_pacer_skips_a_backlog_beyond_max_catchup_and_counts_an_overrun():
    p = RealtimePacer(period=0.002, start=0.0, max_catchup=20)
    assert p.due(1.0) == 20
    p.advanced(20)
    assert p.overruns == 1 and p.skipped == 480
    assert p.due(1.0) == 0
    assert p.due(1.002) == 1


def test_rate_gate_fires_once_per_period():
    g = RateGate(0.5)
    fired = [t for t in (0.0, 0.1, 0.49, 0.5, 0.9, 1.0, 1.01) if g.due(t)]
    assert fired == [0.0, 0.5, 1.0]


def test_rtf_is_sim_over_wall_time():
    m = RtfMeter(window=2.0)
    assert math.isnan(m.value())
    for i in range(11):
        m.add(wall=0.1 * i, sim=5.0 * 0.1 * i)
    assert m.value() == pytest.approx(5.0)
