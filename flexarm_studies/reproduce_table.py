"""The table of `bench/reproduce.py`: every paper's headline figures beside flexarm's, as
Markdown (paper | figure | paper value | flexarm value | note).

A study is a :class:`Section` of :class:`Row` s. A section that could not be measured keeps
the paper's figures and says why in the flexarm column: ``not implemented`` (the method's
module is absent), ``not measured (time limit)`` or ``failed: <reason>`` — never a number.
The studies themselves are in :mod:`.reproduce_studies`.
"""
from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

STATUSES = ('measured', 'not implemented', 'skipped', 'failed')


@dataclass(frozen=True)
class Row:
    """One figure: the paper's value and flexarm's (text, units included), and a note that
    explains a difference or a shortfall."""

    figure: str
    paper_value: str
    flexarm_value: str
    note: str = ''


@dataclass(frozen=True)
class Section:
    """One paper's study: tag (e.g. '[DelayKF]'), rows; status one of STATUSES; reason for
    a status other than 'measured'; seconds it took to measure."""

    tag: str
    title: str
    rows: tuple[Row, ...]
    status: str = 'measured'
    reason: str = ''
    seconds: float = 0.0


def unmeasured(tag: str, title: str, figures: Sequence[tuple[str, str]], status: str,
               reason: str) -> Section:
    """A section for a study that was not measured: every (figure, paper value) with the
    flexarm column naming the status (``not implemented``, ``not measured (time limit)``,
    ``failed``) and `reason` as the note. Raises ValueError for an unknown status."""
    if status not in STATUSES or status == 'measured':
        raise ValueError(f'status = {status!r}: expected one of '
                         + ', '.join(s for s in STATUSES if s != 'measured'))
    cell = {'not implemented': 'not implemented', 'skipped': 'not measured (time limit)',
            'failed': 'failed'}[status]
    return Section(tag, title, tuple(Row(f, p, cell, reason) for f, p in figures), status,
                   reason)


def _cell(text: str) -> str:
    return str(text).replace('|', '\\|').replace('\n', ' ').strip()


def markdown(sections: Sequence[Section], preamble: Sequence[str] = ()) -> str:
    """The Markdown page: preamble lines, one table of every section's rows, then one line
    per section with its status and time."""
    out = list(preamble)
    if out:
        out.append('')
    out += ['| paper | figure | paper value | flexarm value | note |',
            '|---|---|---|---|---|']
    for s in sections:
        for r in s.rows:
            out.append(f'| {_cell(s.tag)} | {_cell(r.figure)} | {_cell(r.paper_value)} | '
                       f'{_cell(r.flexarm_value)} | {_cell(r.note)} |')
    out += ['', 'Studies in this run:', '']
    for s in sections:
        what = s.status if s.status == 'measured' else f'{s.status}: {s.reason}'
        out.append(f'- {s.tag} {s.title}: {what} ({s.seconds:.0f} s)')
    return '\n'.join(out) + '\n'
