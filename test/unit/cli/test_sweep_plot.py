"""The `flexarm sweep` PNG of every kind, from rows shaped as the tasks write them (settling
times inf/nan included)."""
from __future__ import annotations

import math

import pytest

from flexarm_nodes.cli.sweep_plot import write_sweep_png
from flexarm_nodes.offline.sweep_spec import SweepKind

PNG = b'\x89PNG\r\n\x1a\n'


def _rows(kind: SweepKind) -> list[dict]:
    if kind is SweepKind.GA_RESTARTS:
        return [{'restart': i, 'seed': i, 'fitness_ratio': 0.3 + 0.01 * i,
                 'settling_s': 1.5 if i else math.nan} for i in range(5)]
    if kind is SweepKind.DELAY_MAP:
        return [{'delay': h, 'q0': q0, 'r': r, 'rms_ratio': 0.1 * (h + 1)}
                for r in (1.0, 10.0, 30.0, 100.0) for q0 in (1e6, 1e8) for h in (0, 3)]
    return [{'frequency_factor': 1 + 0.01 * i, 'quintic_residual_energy': 1e-3 * (i + 1),
             'quintic_settling_s': math.inf if i == 0 else 3.0 + i,
             'ga_residual_energy': 1e-4 * (i + 1), 'ga_settling_s': 2.0 + i}
            for i in range(8)]


@pytest.mark.parametrize('kind', list(SweepKind), ids=lambda k: k.value)
def test_every_kind_draws_a_png(kind, tmp_path):
    path = write_sweep_png(kind, _rows(kind), tmp_path / f'{kind.value}.png', 'title')
    assert path.read_bytes()[:8] == PNG
