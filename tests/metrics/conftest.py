"""Every episode the metrics tests measure is also measured by the reference computation.

:func:`hgtp_sumo.metrics.episode.compute` is wrapped for each test of this folder (the name the
test module imported and the one the plots import): the wrapper computes the metrics, computes
them again pair by pair over all steps (:func:`reference_metrics.reference_compute`) and asserts
that both agree to 1e-9, so the fixtures of these tests are the regression set of the fast
computation too.
"""

from __future__ import annotations

import pytest
from reference_metrics import assert_same, reference_compute

from hgtp_sumo.metrics import episode


@pytest.fixture(autouse=True)
def compute_checked_against_the_reference(request, monkeypatch):
    real = episode.compute
    calls = []

    def checked(log, success, **kw):
        got = real(log, success, **kw)
        assert_same(got, reference_compute(log, success, **kw))
        calls.append(log)
        return got

    monkeypatch.setattr(episode, "compute", checked)
    if getattr(request.module, "compute", None) is real:
        monkeypatch.setattr(request.module, "compute", checked)
    return calls
