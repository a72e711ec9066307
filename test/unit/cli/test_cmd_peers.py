"""`flexarm peers`: shell lines for this host, or exit 2 with one line."""
import shlex
import subprocess

from flexarm_nodes.cli.main import main


def test_lines_can_be_evaluated_by_a_shell(monkeypatch, capsys):
    monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
    monkeypatch.delenv('ROS_AUTOMATIC_DISCOVERY_RANGE', raising=False)
    assert main(['peers', '192.168.10.2', 'arm-b.lab', '--domain', '7']) == 0
    out = capsys.readouterr().out
    script = out + '\necho "$ROS_DOMAIN_ID|$ROS_AUTOMATIC_DISCOVERY_RANGE|$ROS_STATIC_PEERS"'
    got = subprocess.run(['sh', '-c', script], capture_output=True, text=True, timeout=30)
    assert got.stdout.strip() == '7|LOCALHOST|192.168.10.2;arm-b.lab'
    assert 'ports 7000-7399 and 9160-9223 (domain 7)' in out
    assert 'unauthenticated and unencrypted' in out


def test_without_peers_it_reports_the_environment(monkeypatch, capsys):
    monkeypatch.setenv('ROS_STATIC_PEERS', '10.0.0.2')
    monkeypatch.setenv('ROS_DOMAIN_ID', '3')
    monkeypatch.delenv('ROS_LOCALHOST_ONLY', raising=False)
    assert main(['peers']) == 0
    out = capsys.readouterr().out
    assert f'export ROS_STATIC_PEERS={shlex.quote("10.0.0.2")}' in out
    assert 'export ROS_DOMAIN_ID=3' in out and '7410' not in out


def test_bad_peer_list_is_exit_2_with_one_line(monkeypatch, capsys):
    monkeypatch.setenv('ROS_STATIC_PEERS', '10.0.0.2,10.0.0.3')
    assert main(['peers']) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and 'separate peers with ";"' in err
