"""LockstepGate: arrival sets per stamp, resend and timeout decisions (wall time injected)."""
from flexarm_nodes.sim.lockstep import Action, LockstepGate


def test_steps_only_when_every_input_stamped_t_k_arrived():
    g = LockstepGate(['motor_effort', 'pzt_voltage'], resend=0.5, timeout=0.0)
    g.begin(2_000_000, now=0.0)
    assert g.poll(0.01) is Action.WAIT
    assert g.arrive('motor_effort', 2_000_000)
    assert g.missing() == ('pzt_voltage',)
    assert not g.arrive('pzt_voltage', 0)  # an old stamp does not count
    assert g.late == 1
    assert g.poll(0.02) is Action.WAIT
    assert g.arrive('pzt_voltage', 2_000_000)
    assert g.poll(0.03) is Action.STEP


def test_inputs_for_a_later_stamp_are_kept_until_it_is_waited_for():
    g = LockstepGate(['motor_effort'], resend=0.5, timeout=0.0)
    g.begin(0, now=0.0)
    assert not g.arrive('motor_effort', 2_000_000)
    assert not g.ready()
    g.begin(2_000_000, now=0.1)
    assert g.ready()


def test_resend_while_waiting_and_wait_forever_with_timeout_zero():
    g = LockstepGate(['motor_effort'], resend=0.5, timeout=0.0)
    g.begin(0, now=10.0)
    assert g.poll(10.4) is Action.WAIT
    assert g.poll(10.5) is Action.RESEND
    assert g.poll(10.6) is Action.WAIT
    assert g.poll(11.0) is Action.RESEND
    assert g.poll(1000.0) is Action.RESEND
    assert g.misses == 0 and g.resends == 3


def test_timeout_counts_a_miss():
    g = LockstepGate(['motor_effort'], resend=0.5, timeout=2.0)
    g.begin(0, now=0.0)
    assert g.poll(1.9) is Action.RESEND
    assert g.poll(2.0) is Action.TIMEOUT
    assert g.misses == 1


def test_unknown_topic_is_ignored():
    g = LockstepGate(['motor_effort'], resend=0.0, timeout=0.0)
    g.begin(0, now=0.0)
    assert not g.arrive('estimate', 0)
    assert g.poll(1.0) is Action.WAIT
