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
