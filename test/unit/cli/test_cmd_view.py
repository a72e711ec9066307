"""`flexarm view`: options checked before anything starts (exit 2, one line), the rest handed
to the foxglove_relay node as parameters (node patched)."""
import pytest

from flexarm_nodes.cli.main import main


@pytest.mark.parametrize('argv, reason', [
    (['--port', '70000'], 'flexarm view: --port 70000: out of range [0, 65535]'),
    (['--port', '-1'], 'flexarm view: --port -1: out of range [0, 65535]'),
    (['--host', ''], 'flexarm view: --host: empty'),
    (['--nice', '20'], 'flexarm view: --nice 20: out of range [0, 19]'),
    (['-e', '('], "flexarm view: -e '(' is not a valid regular expression"),
    (['-x', '[a'], "flexarm view: -x '[a' is not a valid regular expression"),
])
def test_bad_options_are_exit_2_with_one_line(argv, reason, capsys, monkeypatch):
    from flexarm_nodes.nodes import foxglove_relay

    monkeypatch.setattr(foxglove_relay, 'main', lambda *a: pytest.fail('node started'))
    assert main(['view', *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(reason) and err.count('\n') == 1


def test_options_become_node_parameters(monkeypatch):
    from flexarm_nodes.nodes import foxglove_relay

    seen = {}

    def fake_main(argv, overrides):
        seen['argv'] = argv
        seen['params'] = {p.name: p.value for p in overrides}
        return 0

    monkeypatch.setattr(foxglove_relay, 'main', fake_main)
    assert main(['view', '--host', '0.0.0.0', '--port', '0', '-e', 'joint', '-x', 'status',
                 '--reliable', '--nice', '0', '--namespace', '/arm2', '--use-sim-time']) == 0
    assert seen['params'] == {'host': '0.0.0.0', 'port': 0, 'include_regex': 'joint',
                              'exclude_regex': 'status', 'reliable': True, 'niceness': 0}
    assert seen['argv'][1:] == ['--ros-args', '-r', '__ns:=/arm2', '-p', 'use_sim_time:=true']


def test_defaults_are_loopback_8765_best_effort_nice_10(monkeypatch):
    from flexarm_nodes.nodes import foxglove_relay

    seen = {}
    monkeypatch.setattr(foxglove_relay, 'main', lambda argv, overrides: seen.update(
        {p.name: p.value for p in overrides}) or 0)
    assert main(['view']) == 0
    assert seen == {'host': '127.0.0.1', 'port': 8765, 'include_regex': '', 'exclude_regex': '',
                    'reliable': False, 'niceness': 10}
