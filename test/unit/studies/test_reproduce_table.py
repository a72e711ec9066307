"""The table of bench/reproduce.py (`flexarm_studies/reproduce_table.py`) and the
[Liang2024] hook: a missing study shows "not implemented", never a number."""
from __future__ import annotations

import re

import pytest

from flexarm_studies import reproduce_studies as rs
from flexarm_studies.reproduce_table import Row, Section, markdown, unmeasured


def test_a_missing_study_prints_not_implemented_for_each_paper_figure():
    sec = unmeasured('[Liang2024]', 'collocation', (('peak', '-62 %'), ('duration', '-71 %')),
                     'not implemented', 'module absent')
    text = markdown([sec])
    rows = [ln for ln in text.splitlines() if ln.startswith('| [Liang2024]')]
    assert rows == ['| [Liang2024] | peak | -62 % | not implemented | module absent |',
                    '| [Liang2024] | duration | -71 % | not implemented | module absent |']
    assert '[Liang2024] collocation: not implemented: module absent' in text


def test_measured_rows_skipped_and_failed_studies_share_one_table():
    ok = Section('[A]', 'a', (Row('x', '1 s', '1.1 s', 'close'),))
    skip = unmeasured('[B]', 'b', (('y', '2'),), 'skipped', 'time limit')
    bad = unmeasured('[C]', 'c', (('z', '3'),), 'failed', 'ValueError: a | b')
    text = markdown([ok, skip, bad], ['# title'])
    assert text.startswith('# title\n\n| paper | figure | paper value | flexarm value | note |')
    assert '| [A] | x | 1 s | 1.1 s | close |' in text
    assert '| [B] | y | 2 | not measured (time limit) | time limit |' in text
    assert '| [C] | z | 3 | failed | ValueError: a \\| b |' in text     # pipes escaped
    with pytest.raises(ValueError, match="status = 'measured'"):
        unmeasured('[D]', 'd', (), 'measured', '')


def test_the_liang_hook_reports_an_absent_module_without_numbers(monkeypatch):
    monkeypatch.setattr(rs, 'LIANG_MODULE', 'flexarm_studies.no_such_module_for_the_test')
    sec = rs.liang2024()
    assert sec.status == 'not implemented' and sec.rows
    for r in sec.rows:
        assert r.flexarm_value == 'not implemented'
        assert not re.search(r'\d', r.flexarm_value)


def test_the_liang_hook_calls_run_comparison_and_keeps_its_rows(monkeypatch, tmp_path):
    pkg = tmp_path / 'fake_liang.py'
    pkg.write_text("def run_comparison():\n"
                   "    return [{'figure': 'peak', 'paper': '-62 %', 'flexarm': '-50 %',\n"
                   "             'note': 'n'}]\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(rs, 'LIANG_MODULE', 'fake_liang')
    sec = rs.liang2024()
    assert sec.status == 'measured'
    assert sec.rows == (Row('peak', '-62 %', '-50 %', 'n'),)
