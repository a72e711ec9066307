"""The realtime command gate (sim/command_gate.py): integrate only while the torque loop keeps
up; hold sim time for a late answer; run on (braking) when the stream is absent."""
import pytest

from flexarm_nodes.sim.command_gate import CommandGate

T = 2_000_000  # 500 Hz


def test_no_controller_yet_means_absent_and_the_plant_runs_at_wall_pace():
    g = CommandGate(T, max_lag=1, wait_s=0.1)
    assert g.absent and g.may_step(0, now=0.0) and g.may_step(T, now=0.002)


def test_answered_stream_steps_while_the_answer_is_within_the_lag():
    g = CommandGate(T, max_lag=1, wait_s=0.1)
    g.answered(0)
    assert g.may_step(0, 0.0) and g.may_step(T, 0.002)     # answer to t_0 covers t_1 (lag 1)
    assert not g.may_step(2 * T, 0.004)                     # t_0 is two samples old: hold
    assert g.waiting and g.waits == 1


def test_a_late_answer_releases_the_held_step_and_the_wait_is_accounted():
    g = CommandGate(T, max_lag=0, wait_s=0.1)
    g.answered(0)
    assert g.may_step(0, 0.0)
    assert not g.may_step(T, 0.010)
    assert not g.may_step(T, 0.050)                         # still within wait_s
    g.answered(T)
    assert g.may_step(T, 0.060)
    assert not g.waiting and g.waited_s == pytest.approx(0.050)


def test_silence_longer_than_wait_s_declares_the_stream_absent():
    g = CommandGate(T, max_lag=1, wait_s=0.1)
    g.answered(0)
    g.may_step(0, 0.0)
    g.may_step(T, 0.002)
    assert not g.may_step(2 * T, 0.004)
    assert g.may_step(2 * T, 0.105)                         # waited 0.1 s: absent, run on
    assert g.absent and g.absent_events == 1
    assert g.may_step(3 * T, 0.107)                         # no further waits while absent


def test_a_restarted_controller_makes_the_stream_present_again():
    g = CommandGate(T, max_lag=1, wait_s=0.1)
    g.answered(0)
    g.may_step(5 * T, 1.0)
    g.may_step(5 * T, 1.2)
    assert g.absent
    g.answered(40 * T)                                      # answers the newest sample it saw
    assert not g.absent and g.may_step(40 * T, 2.0)
    assert not g.may_step(42 * T, 2.004)                    # and paces the plant again


def test_an_older_answer_never_moves_the_last_answer_back():
    g = CommandGate(T, max_lag=0, wait_s=0.1)
    g.answered(10 * T)
    g.answered(3 * T)
    assert g.last_answer_ns == 10 * T


@pytest.mark.parametrize('kw', [dict(max_lag=-1), dict(wait_s=0.0), dict(wait_s=-1.0)])
def test_bad_settings_are_refused(kw):
    with pytest.raises(ValueError):
        CommandGate(T, **kw)
