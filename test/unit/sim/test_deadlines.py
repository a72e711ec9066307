"""Plant-side command deadlines: an answer later than one period after its sample, or none."""
from flexarm_nodes.sim.deadlines import CommandDeadlines

T = 0.002
MS = 1_000_000


def test_answers_within_a_period_are_on_time_later_ones_and_missing_ones_late():
    d = CommandDeadlines(('motor_effort', 'pzt_voltage'), T, horizon=3)
    d.published(0, 1.000)
    assert d.answered('motor_effort', 0, 1.0005) is False   # the first answer starts counting
    d.published(2 * MS, 1.002)
    assert d.answered('motor_effort', 2 * MS, 1.0035) is False   # 1.5 ms: on time
    d.published(4 * MS, 1.004)
    assert d.answered('motor_effort', 4 * MS, 1.0065) is True    # 2.5 ms: late
    d.published(6 * MS, 1.006)                                   # never answered ...
    d.published(8 * MS, 1.008)
    assert d.answered('motor_effort', 8 * MS, 1.0085) is False   # ... skipped: late
    assert d.answered('motor_effort', 8 * MS, 1.0090) is False   # a resend counts nothing
    v = d.values()
    assert (v['motor_effort_cycles'], v['motor_effort_late']) == ('4', '2')
    assert v['motor_effort_late_pct'] == '50.000'
    assert (v['pzt_voltage_cycles'], v['pzt_voltage_late_pct']) == ('0', 'nan')


def test_samples_left_unanswered_past_the_horizon_are_late():
    d = CommandDeadlines(('motor_effort',), T, horizon=2)
    d.answered('motor_effort', 0, 0.0)
    for k in range(1, 6):
        d.published(k * 2 * MS, k * T)
    assert d.values()['motor_effort_late'] == '3'   # 5 pending, 2 kept: 3 fell out


def test_samples_before_count_from_are_not_counted():
    d = CommandDeadlines(('motor_effort',), T, count_from_ns=4 * MS)
    d.answered('motor_effort', 0, 0.0)             # first answer: counting may start
    for k in range(4):                             # 0, 2, 4, 6 ms, each answered 3 ms late
        d.published(k * 2 * MS, k * T)
        d.answered('motor_effort', k * 2 * MS, k * T + 0.003)
    v = d.values()
    assert (v['motor_effort_cycles'], v['motor_effort_late']) == ('2', '2')
