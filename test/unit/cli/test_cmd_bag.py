"""`flexarm bag info/recover` and `flexarm record` option checks: exit 2 with one line."""
from __future__ import annotations

import pytest

from flexarm_nodes.cli.main import main


@pytest.fixture
def bag(tmp_path):
    from flexarm_nodes.bag.interfaces import TopicInfo
    from flexarm_nodes.bag.writer import BagWriter

    with BagWriter(tmp_path / 'b') as w:
        w.add_topic(TopicInfo('/s', 'std_msgs/msg/String'))
        w.write('/s', b'\x00\x01\x00\x00\x02\x00\x00\x00a\x00', 5)
    return tmp_path / 'b'


def test_info_prints_topics(bag, capsys):
    assert main(['bag', 'info', str(bag), '--check']) == 0
    out = capsys.readouterr().out
    assert '/s' in out and 'std_msgs/msg/String' in out and 'all chunks valid' in out


@pytest.mark.parametrize('damage', ['no_metadata', 'garbage_file', 'not_a_dir'])
def test_info_on_bad_bag_exits_2_with_one_line(bag, capsys, damage):
    target = bag
    if damage == 'no_metadata':
        (bag / 'metadata.yaml').unlink()
    elif damage == 'garbage_file':
        (bag / 'b_0.mcap').write_bytes(b'\x00' * 64)
    else:
        target = bag / 'metadata.yaml'
        target.write_text('- just a list')
    assert main(['bag', 'info', str(target)]) == 2
    err = capsys.readouterr().err
    assert err.startswith('flexarm bag info: ') and err.count('\n') == 1


def test_recover_on_empty_dir_exits_2(tmp_path, capsys):
    assert main(['bag', 'recover', str(tmp_path)]) == 2
    assert 'no <name>_<i>.mcap' in capsys.readouterr().err


@pytest.mark.parametrize('argv, text', [
    (['--max-size', '-1'], '--max-size -1'),
    (['--max-duration', 'nan'], '--max-duration nan'),
    (['-e', '(unclosed'], "-e '(unclosed' is not a valid regular expression"),
])
def test_record_rejects_bad_options(tmp_path, capsys, argv, text):
    assert main(['record', '--out', str(tmp_path / 'x')] + argv) == 2
    err = capsys.readouterr().err
    assert text in err and err.count('\n') == 1


def test_record_refuses_existing_out(tmp_path, capsys):
    assert main(['record', '--out', str(tmp_path)]) == 2
    assert 'already exists' in capsys.readouterr().err


@pytest.mark.parametrize('argv, text', [
    (['--rate', '0'], '--rate 0.0'),
    (['--start-offset', '-1'], '--start-offset -1.0'),
    (['--remap', 'nonsense'], "--remap 'nonsense': expected FROM:=TO"),
    (['-x', '[bad'], "-x '[bad' is not a valid regular expression"),
])
def test_play_rejects_bad_options(bag, capsys, argv, text):
    assert main(['play', str(bag)] + argv) == 2
    err = capsys.readouterr().err
    assert text in err and err.count('\n') == 1


def test_play_on_a_foreign_path_exits_2(tmp_path, capsys):
    assert main(['play', str(tmp_path)]) == 2
    assert 'no metadata.yaml' in capsys.readouterr().err
