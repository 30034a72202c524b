"""CI subset of ``reproduce --authors-runs``: four of the authors' logged runs (one per scenario,
hierarchical 3D), each run in SUMO with their settings through the batch runner, and our outcome
class and descriptors asserted equal to those of their own log; the report has their rows."""

import math

import pytest

from hgtp_sumo.reproduce.authors import CI_SUBSET, reproduce_authors

#: What the authors' own logs of :data:`CI_SUBSET` show (our classifier on their trajectories).
EXPECTED = {
    "easy_merge": "merged_ahead",
    "hard_merge": "merged_ahead",
    "overtaking": "overtook_merged_back",
    "far_overtaking": "overtook_merged_back",
}


@pytest.fixture(scope="module")
def result(tmp_path_factory):
    # diagnostics off: they re-run disagreements only, and every run here must agree
    return reproduce_authors(tmp_path_factory.mktemp("authors-ci"), ids=CI_SUBSET, workers=2, progress=False,
                             diagnostics=False)


def test_one_run_per_scenario_hierarchical_3d(result):
    runs = [c.run for c in result.comparisons]
    assert sorted(r.scenario for r in runs) == sorted(EXPECTED)
    assert all(r.planner == "hierarchical_3d" for r in runs)
    assert {r.human for r in runs} == {"optimizer", "follower"}


def test_outcome_class_agrees_with_the_authors_log(result):
    for c in result.comparisons:
        assert c.status == "ok", (c.run.id, c.reason)
        assert c.theirs.kind == EXPECTED[c.run.scenario], c.run.id
        assert c.ours.kind == c.theirs.kind, (c.run.id, c.ours.kind, c.theirs.kind)
        assert c.agrees, (c.run.id, c.agreement.differences)  # lanes, change times, order, yield
        assert not c.ours.collision
        assert math.isfinite(c.rms_ego_m) and math.isfinite(c.rms_human_m)
        if c.theirs.kind == "overtook_merged_back":  # out and back within a second of theirs
            assert c.ours.out_time_s == pytest.approx(c.theirs.out_time_s, abs=1.0), c.run.id
            assert c.ours.back_time_s == pytest.approx(c.theirs.back_time_s, abs=1.0), c.run.id


def test_report_rows_and_overlays(result):
    text = result.report.read_text()
    assert "Agreement with the authors' runs: **4 of 4** (trivial baseline **" in text.splitlines()[2]
    for c in result.comparisons:
        assert f"`{c.run.id.split('/')[-1]}`" in text
        assert c.plot is not None and c.plot.is_file() and c.plot.stat().st_size > 10_000
    assert (result.out_dir / "authors_runs.json").is_file()
