"""Malformed and foreign bags give one-line BagErrors, never a traceback."""
from __future__ import annotations

import pytest
import yaml

from flexarm_nodes.bag.errors import BagError
from flexarm_nodes.bag.reader import BagReader
from flexarm_nodes.bag.recover import recover


def _meta(bag):
    return yaml.safe_load((bag / 'metadata.yaml').read_text())


def _set_meta(bag, doc):
    (bag / 'metadata.yaml').write_text(yaml.safe_dump(doc))


def _case_no_metadata(bag):
    (bag / 'metadata.yaml').unlink()
    return 'no metadata.yaml'


def _case_yaml_garbage(bag):
    (bag / 'metadata.yaml').write_text('rosbag2_bagfile_information: [unclosed\n  : :')
    return 'not valid YAML'


def _case_foreign_top_key(bag):
    _set_meta(bag, {'something_else': {}})
    return 'not a rosbag2 bag'


def _case_future_version(bag):
    doc = _meta(bag)
    doc['rosbag2_bagfile_information']['version'] = 10
    _set_meta(bag, doc)
    return 'version 10 not supported'


def _case_sqlite(bag):
    doc = _meta(bag)
    doc['rosbag2_bagfile_information']['storage_identifier'] = 'sqlite3'
    _set_meta(bag, doc)
    return "storage 'sqlite3' not supported"


def _case_missing_key(bag):
    doc = _meta(bag)
    del doc['rosbag2_bagfile_information']['topics_with_message_count']
    _set_meta(bag, doc)
    return "missing key 'topics_with_message_count'"


def _case_missing_file(bag):
    (bag / 'run_0.mcap').unlink()
    return 'missing'


def _case_not_mcap(bag):
    (bag / 'run_0.mcap').write_bytes(b'#ROSBAG V2.0\n' + bytes(100))
    return 'not an MCAP file'


def _case_truncated_header(bag):
    (bag / 'run_0.mcap').write_bytes((bag / 'run_0.mcap').read_bytes()[:40])
    return 'run_0.mcap'


def _case_unfinished(bag):
    data = (bag / 'run_0.mcap').read_bytes()
    (bag / 'run_0.mcap').write_bytes(data[:len(data) - 200])
    return 'run_0.mcap'


def _case_bad_qos(bag):
    doc = _meta(bag)
    tm = doc['rosbag2_bagfile_information']['topics_with_message_count'][0]['topic_metadata']
    tm['offered_qos_profiles'][0]['reliability'] = 'sometimes'
    _set_meta(bag, doc)
    return "reliability = 'sometimes'"


CASES = [_case_no_metadata, _case_yaml_garbage, _case_foreign_top_key, _case_future_version,
         _case_sqlite, _case_missing_key, _case_missing_file, _case_not_mcap,
         _case_truncated_header, _case_unfinished, _case_bad_qos]


@pytest.mark.parametrize('damage', CASES, ids=lambda f: f.__name__[6:])
def test_malformed_bag_gives_one_line_error(tmp_path, write_bag, damage):
    bag = write_bag(tmp_path / 'run', n=200)
    expected = damage(bag)
    with pytest.raises(BagError) as err:
        BagReader(bag).verify()
    text = str(err.value)
    assert expected in text and '\n' not in text


def test_path_that_does_not_exist_or_is_a_plain_file(tmp_path):
    with pytest.raises(BagError, match='no such file'):
        BagReader(tmp_path / 'nope')
    (tmp_path / 'x.bag').write_bytes(b'#ROSBAG V2.0\n')
    with pytest.raises(BagError, match='not an MCAP file'):  # a file is read as a bare .mcap
        BagReader(tmp_path / 'x.bag')


def test_recover_on_foreign_directory(tmp_path):
    with pytest.raises(BagError, match='no <name>_<i>.mcap files'):
        recover(tmp_path)
    (tmp_path / 'a_0.mcap').write_bytes(b'garbage!' * 10)
    with pytest.raises(BagError, match='not an MCAP file'):
        recover(tmp_path)
