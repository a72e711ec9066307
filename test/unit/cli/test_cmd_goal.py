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
