"""A sweep's result table on disk: rows (dicts of scalars, the same keys for every row) as
CSV, and as Parquet when pyarrow is installed (it is optional).

CSV cells: floats as ``repr`` (the shortest text that reads back to the same double, so a
table read back compares equal bit for bit; ``inf``/``nan`` as such), booleans as
``true``/``false``, integers as digits.
"""
from __future__ import annotations

import csv
import importlib.util
import math
from collections.abc import Sequence
from pathlib import Path

from flexarm_nodes.errors import ConfigError


class TableError(ConfigError):
    """The rows do not form a table (keys differ between rows, a non-scalar cell)."""


def columns(rows: Sequence[dict]) -> list[str]:
    """The shared column names (the first row's order). Raises TableError."""
    if not rows:
        return []
    cols = list(rows[0])
    for i, r in enumerate(rows):
        if list(r) != cols:
            raise TableError(f'row {i}: columns {list(r)}: expected {cols}')
        for k, v in r.items():
            if not isinstance(v, (bool, int, float, str)):
                raise TableError(f'row {i}: {k} = {v!r}: expected a number, bool or string')
    return cols


def _cell(v) -> str:
    if isinstance(v, bool):
        return 'true' if v else 'false'
    if isinstance(v, float):
        return repr(v)
    return str(v)


def write_csv(rows: Sequence[dict], path: Path) -> Path:
    """Write `rows` to `path` (CSV, header first). Raises TableError or OSError."""
    cols = columns(rows)
    with open(path, 'w', newline='') as fh:
        w = csv.writer(fh)
        w.writerow(cols)
        for r in rows:
            w.writerow([_cell(r[c]) for c in cols])
    return path


def _parse(text: str):
    if text in ('true', 'false'):
        return text == 'true'
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def read_csv(path: Path) -> list[dict]:
    """Rows of a CSV written by write_csv, cells converted back (bool, int, float, str)."""
    with open(path, newline='') as fh:
        r = csv.reader(fh)
        cols = next(r, [])
        return [dict(zip(cols, (_parse(c) for c in line))) for line in r]


def parquet_available() -> bool:
    return importlib.util.find_spec('pyarrow') is not None


def write_parquet(rows: Sequence[dict], path: Path) -> Path | None:
    """Write `rows` to `path` as Parquet if pyarrow is installed (else None)."""
    if not parquet_available():
        return None
    import pyarrow as pa
    import pyarrow.parquet as pq

    cols = columns(rows)
    pq.write_table(pa.table({c: [r[c] for r in rows] for c in cols}), path)
    return path


def same_tables(a: Sequence[dict], b: Sequence[dict]) -> bool:
    """Equal row for row and cell for cell (NaN equals NaN; floats bit for bit otherwise)."""
    if len(a) != len(b):
        return False
    for ra, rb in zip(a, b):
        if list(ra) != list(rb):
            return False
        for k, va in ra.items():
            vb = rb[k]
            both_nan = isinstance(va, float) and isinstance(vb, float) and math.isnan(va) \
                and math.isnan(vb)
            if not both_nan and (type(va) is not type(vb) or va != vb):
                return False
    return True
