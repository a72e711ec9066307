"""`flexarm goal` argument validation: exit code 2 with one line, nothing published."""
import pytest

from flexarm_nodes.cli import cmd_goal
from flexarm_nodes.cli.main import main


@pytest.fixture
def no_send(monkeypatch):
    calls = []
    monkeypatch.setattr(cmd_goal, 'send', lambda args, goal, names: calls.append(goal) or 0)
    return calls


@pytest.mark.parametrize('argv, text', [
    (['goal', '0', '1.2', '0'], 'joint2 = 1.2 rad outside its limits [-4, 0.8]'),
    (['goal', '0', '0'], 'expected 3 joint positions, got 2'),
    (['goal', '0', 'nan', '0'], 'must be a finite angle'),
    (['goal', '--deg', '0', '90', '0'], 'joint2 = 1.571 rad outside'),
    (['goal', '--cancel', '1', '2', '3'], '--cancel takes no joint angles'),
    (['goal', '0', '0', '0', '--timeout', '-1'], '--timeout -1'),
])
def test_bad_goal_exits_2_with_one_line(no_send, capsys, argv, text):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert text in err and err.count('\n') == 1
    assert no_send == []


def test_degrees_are_converted(no_send):
    assert main(['goal', '--deg', '90', '-45', '90']) == 0
    assert list(no_send[0]) == pytest.approx([1.5707963, -0.7853982, 1.5707963])


def test_cancel_sends_empty_goal(no_send):
    assert main(['goal', '--cancel']) == 0
    assert no_send == [None]


class ScriptedPlanner:
    """The planner side of `flexarm goal --wait` (ROS-free): instance A accepts the goal
    and is killed at t = 1 s; instance B starts at t = 2 s without a goal, accepts a goal
    published to it and reaches it 1 s later. Time advances 50 ms per spin."""

    def __init__(self, restart: bool = True, other_goal: str = '') -> None:
        from flexarm_nodes.planning.progress import GoalProgress

        self.t = 0.0
        self.sent: list[float] = []
        self.restart = restart
        self.other_goal = other_goal
        self.progress = GoalProgress('me')
        self.accepted_by_b = None

    def publish(self) -> None:
        self.sent.append(self.t)

    def spin(self) -> None:
        self.t += 0.05
        feed = self.progress.on_status
        if self.t < 1.0:
            if self.sent:
                feed({'event': 'accepted', 'goal_id': 'me', 'instance': 'A'})
                feed({'state': 'moving', 'goal_id': 'me', 'instance': 'A'})
        elif self.t >= 2.0 and self.restart:
            if self.accepted_by_b is None and any(s >= 2.0 for s in self.sent):
                self.accepted_by_b = self.t
                feed({'event': 'accepted', 'goal_id': 'me', 'instance': 'B'})
            if self.accepted_by_b is None:
                feed({'state': 'idle', 'goal_id': self.other_goal, 'instance': 'B'})
            else:
                done = self.t - self.accepted_by_b >= 1.0
                feed({'state': 'reached' if done else 'moving', 'goal_id': 'me',
                      'instance': 'B'})

    def follow(self, timeout: float = 10.0) -> int:
        return cmd_goal.follow(self.progress, self.publish, self.spin, lambda: self.t,
                               timeout=timeout, wait=True, label='me')


def test_wait_resends_the_goal_to_a_restarted_planner(capsys):
    sim = ScriptedPlanner()
    assert sim.follow() == 0
    out = capsys.readouterr().out
    assert 'restarted without the goal: resending it' in out and 'goal reached' in out
    assert sim.sent[0] == 0.0 and any(t >= 2.0 for t in sim.sent)
    assert sim.progress.restarts == 1


def test_wait_times_out_while_the_planner_stays_away(capsys):
    sim = ScriptedPlanner(restart=False)
    assert sim.follow(timeout=3.0) == 1
    assert 'timed out after 3 s (accepted)' in capsys.readouterr().err
    assert sim.sent == [0.0]


def test_restarted_planner_following_another_goal_preempts(capsys):
    sim = ScriptedPlanner(other_goal='someone-else')
    assert sim.follow() == 1
    assert 'preempted by someone-else' in capsys.readouterr().err
    assert all(t < 2.0 for t in sim.sent)       # nothing resent over the other goal


class FakeActionClient:
    """The planner side of the action client (ROS-free): answers the request after
    `answer_after` spins, feedback every spin (distance shrinking), then `result` after
    `result_after` spins; `restart_at` spins: a restarted planner lost the goal once."""

    def __init__(self, result=(0, 'reached: distance 0.0090 rad'), result_after=20,
                 answer_after=1, restart_at=None) -> None:
        self.t = 0.0
        self.spins = 0
        self.sent: list[float] = []
        self.cancelled = 0
        self._result, self.result_after, self.answer_after = result, result_after, answer_after
        self.restart_at = restart_at
        self.response = self.feedback = self.result = None
        self.restarts = 0
        self.goal_id = 'abcdef0123'
        self._since = 0
        self.last_heard = -float('inf')
        self.superseded = False
        self.silent_after = None      # spins after which the planner says nothing more

    def send(self) -> None:
        self.sent.append(self.t)
        self.response, self.feedback, self._since = None, None, 0
        self.answer_after = max(self.answer_after - self.spins, 1)   # counted from now

    def cancel(self) -> None:
        self.cancelled += 1

    def spin_once(self) -> None:
        self.t += 0.05
        self.spins += 1
        self._since += 1
        if self._since >= self.answer_after and self.sent:
            self.response = True
        if self.response and (self.silent_after is None or self.spins < self.silent_after):
            self.feedback = (1.0 / self._since, 0.002, (0.9, 1.0))
            self.last_heard = self.t
        if self.restart_at is not None and self.spins == self.restart_at:
            self.restarts += 1
        if self.response and self._since >= self.result_after:
            self.result = self._result

    def follow(self, wait=True, timeout=10.0, interrupted=lambda: False, tty=False) -> int:
        return cmd_goal.follow_action(self, lambda: self.t, timeout=timeout, wait=wait,
                                      tty=tty, interrupted=interrupted)


def test_action_goal_reached_prints_progress_lines_and_exits_0(capsys):
    client = FakeActionClient(result_after=60)
    assert client.follow() == 0
    out = capsys.readouterr().out
    lines = [ln for ln in out.splitlines() if ln.startswith('t=')]
    assert len(lines) >= 3 and all('distance' in ln and 'solve   2.0 ms' in ln for ln in lines)
    assert 'controllability 0.900 1.000' in lines[0]
    assert out.rstrip().endswith('goal reached (reached: distance 0.0090 rad)')


def test_on_a_terminal_the_progress_line_is_redrawn_in_place(capsys):
    assert FakeActionClient(result_after=30).follow(tty=True) == 0
    out = capsys.readouterr().out
    assert out.count('\r') >= 3 and out.count('\n') == 2      # the last line + the verdict


@pytest.mark.parametrize('result, code, text', [
    ((1, 'goal: joint2 = 1.5 rad outside its limits [-4, 0.8] rad'), 2, 'rejected by the '
     'planner: goal: joint2 = 1.5 rad'),
    ((5, 'preempted by goal 1234'), 1, 'ended by the planner: preempted by goal 1234'),
    ((4, 'mpc_planner shutting down'), 1, 'mpc_planner shutting down'),
])
def test_action_goal_failures_exit_with_the_planners_reason(capsys, result, code, text):
    assert FakeActionClient(result=result, result_after=3).follow() == code
    err = capsys.readouterr().err
    assert text in err and err.count('\n') == 1


def test_without_wait_returns_once_the_goal_executes(capsys):
    client = FakeActionClient()
    assert client.follow(wait=False) == 0
    assert 'accepted and executing (not waiting for it)' in capsys.readouterr().out
    assert client.result is None


def test_without_wait_an_invalid_goal_still_exits_2(capsys):
    client = FakeActionClient(result=(1, 'goal: bad'), result_after=1)
    client.spin_once_orig = client.spin_once

    def spin():                     # the result arrives before any feedback
        client.spin_once_orig()
        client.feedback = None
    client.spin_once = spin
    assert client.follow(wait=False) == 2
    assert 'rejected by the planner: goal: bad' in capsys.readouterr().err


def test_timeout_cancels_the_goal_and_exits_1(capsys):
    client = FakeActionClient(result_after=10 ** 6)
    assert client.follow(timeout=2.0) == 1
    assert client.cancelled == 1
    assert 'timed out after 2 s (goal cancelled)' in capsys.readouterr().err


def test_interrupt_cancels_the_goal_and_exits_1(capsys):
    client = FakeActionClient(result_after=10 ** 6)
    assert client.follow(interrupted=lambda: client.spins >= 10) == 1
    assert client.cancelled == 1
    assert 'interrupted: goal cancelled' in capsys.readouterr().err


def test_unanswered_request_is_sent_again(capsys):
    client = FakeActionClient(answer_after=25)      # 1.25 s: the first request is lost
    assert client.follow() == 0
    assert len(client.sent) >= 2 and client.sent[1] == pytest.approx(0.5, abs=0.06)


def test_a_restarted_planner_gets_the_goal_again(capsys):
    client = FakeActionClient(result_after=40, restart_at=10)
    assert client.follow() == 0
    assert 'restarted without the goal: resending it' in capsys.readouterr().out
    assert len(client.sent) == 2


def test_timeout_without_feedback_names_the_likely_cause(capsys):
    client = FakeActionClient(result_after=10 ** 6)
    client.spin_once_orig = client.spin_once

    def spin():                     # accepted, but the planner never ticks
        client.spin_once_orig()
        client.feedback = None
    client.spin_once = spin
    assert client.follow(wait=False, timeout=1.0) == 1
    assert 'no feedback: is the planner receiving joint_states?' in capsys.readouterr().err


def test_an_accepted_goal_the_planner_stops_talking_about_is_resent(capsys):
    """Feedback and status lost (a planner killed and restarted while nothing reached this
    client): after SILENT_RESEND_S without a word on the goal it is sent again."""
    client = FakeActionClient(result_after=10_000)
    client.silent_after = 20
    assert client.follow(timeout=6.0) == 1            # no result: times out in the end
    assert len(client.sent) >= 2
    assert client.sent[1] - 20 * 0.05 >= cmd_goal.SILENT_RESEND_S - 0.1
    assert 'no word from the planner' in capsys.readouterr().out


def test_a_goal_another_one_superseded_is_never_resent():
    """The planner's status names another goal: this one was preempted (its result may be
    late); resending it would take the arm back from the newer goal."""
    client = FakeActionClient(result_after=10_000)
    client.silent_after = 20
    client.superseded = True
    assert client.follow(timeout=6.0) == 1
    assert len(client.sent) == 1
