"""The ind6 identification study on a short run: the plant in-process, both cases, the
Table-4-style text (the full run is `flexarm identify-dynamics --study`,
docs/identification.md)."""
from __future__ import annotations

import numpy as np

from flexarm_nodes.identification.excitation import ExcitationSettings
from flexarm_studies.ind6_identification import StudySettings, run_study
from flexarm_studies.ind6_identification_text import study_lines


def test_a_short_study_gives_consistent_estimates_and_the_papers_table_next_to_ours():
    s = StudySettings(excitation=ExcitationSettings(period=3.0, periods=1, iterations=0),
                      validation_period=3.0)
    result = run_study(s)
    assert [c.name for c in result.cases] == ['clean', 'noisy + friction mismatch']
    for case in result.cases:
        by = {(v.method, v.friction): v for v in case.variants}
        for fr in (False, True):
            assert by[('consistent', fr)].ident.status == 'ok'
            assert by[('consistent', fr)].ident.impossible == ()
        # the friction-aware model explains the torque far better than the frictionless one
        assert np.all(by[('consistent', True)].rms < 0.5 * by[('ols', False)].rms)
    text = '\n'.join(study_lines(result))
    assert '[Liang2024] Table 4 R1 (P1)' in text and '(P2 − P1) / P2 [%]' in text
