"""CI subset of ``reproduce --authors-runs``: four of the authors' logged runs (one per scenario,
hierarchical 3D), each run in SUMO with their settings through the batch runner, and our outcome
class asserted equal to the one our classifier gives their own log; the report has their rows."""

import math

import pytest

from hgtp_sumo.reproduce_authors import CI_SUBSET, reproduce_authors

#: What the authors' own logs of :data:`CI_SUBSET` show (our classifier on their trajectories).
EXPECTED = {
    "easy_merge": "merged_ahead",
    "hard_merge": "merged_ahead",  # at 4.4 s in theirs
    "overtaking": "stayed_behind",
    "far_overtaking": "stayed_behind",
}


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    return reproduce_authors(tmp_path_factory.mktemp("authors-ci"), ids=CI_SUBSET, workers=2, progress=False)


def test_one_run_per_scenario_hierarchical_3d(result):
    runs = [c.run for c in result.comparisons]
    assert sorted(r.scenario for r in runs) == sorted(EXPECTED)
    assert all(r.planner == "hierarchical_3d" for r in runs)


def test_outcome_class_agrees_with_the_authors_log(result):
    for c in result.comparisons:
        assert c.status == "ok", (c.run.id, c.reason)
        assert c.theirs.kind == EXPECTED[c.run.scenario], c.run.id
        assert c.ours.kind == c.theirs.kind, (c.run.id, c.ours.kind, c.theirs.kind)
        assert not c.ours.collision
        assert math.isfinite(c.rms_ego_m) and math.isfinite(c.rms_human_m)


def test_report_rows_and_overlays(result):
    text = result.report.read_text()
    assert "Outcome class agrees in 4 of 4 runs" in text
    for c in result.comparisons:
        assert f"`{c.run.id.split('/')[-1]}`" in text
        assert c.plot is not None and c.plot.is_file() and c.plot.stat().st_size > 10_000
    assert (result.out_dir / "authors_runs.json").is_file()
