"""Sweep result tables: CSV written and read back compares equal bit for bit (inf, nan,
bools included); rows that are not a table are refused with the row named."""
from __future__ import annotations

import math

import pytest

from flexarm_nodes.offline.sweep_table import (
    TableError,
    columns,
    parquet_available,
    read_csv,
    same_tables,
    write_csv,
    write_parquet,
)

ROWS = [{'draw': 0, 'x': 0.1 + 0.2, 'ok': True, 'settling_s': math.inf, 'note': 'a'},
        {'draw': 1, 'x': 1e-300 / 3, 'ok': False, 'settling_s': math.nan, 'note': 'b c'}]


def test_csv_round_trip_is_exact(tmp_path):
    path = write_csv(ROWS, tmp_path / 'results.csv')
    assert path.read_text().splitlines()[0] == 'draw,x,ok,settling_s,note'
    back = read_csv(path)
    assert same_tables(back, ROWS)
    assert back[0]['x'] == 0.30000000000000004 and back[0]['ok'] is True


def test_same_tables_sees_one_ulp_and_types():
    other = [dict(r) for r in ROWS]
    other[0]['x'] = math.nextafter(other[0]['x'], 1.0)
    assert not same_tables(ROWS, other)
    other[0]['x'] = ROWS[0]['x']
    other[1]['draw'] = 1.0                    # an int column must stay int
    assert not same_tables(ROWS, other)
    assert not same_tables(ROWS, ROWS[:1])


def test_rows_with_other_columns_are_refused():
    with pytest.raises(TableError, match=r"^row 1: columns \['a'\]: expected \['a', 'b'\]$"):
        columns([{'a': 1, 'b': 2}, {'a': 1}])
    with pytest.raises(TableError, match=r"^row 0: b = \[1\]: expected a number, bool or"):
        columns([{'a': 1, 'b': [1]}])


def test_parquet_only_with_pyarrow(tmp_path):
    out = write_parquet(ROWS, tmp_path / 'results.parquet')
    if not parquet_available():
        assert out is None and not (tmp_path / 'results.parquet').exists()
        return
    import pyarrow.parquet as pq

    assert pq.read_table(out).to_pylist()[0]['draw'] == 0
