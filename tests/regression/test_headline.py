"""CI regression scenarios: the paper's headline outcomes, guarded by golden metrics.

Four 15 s episodes of the authors' scenarios (real libsumo, real planners, real value tables), run
in parallel by the batch runner exactly as ``hgtp-sumo reproduce`` runs them
(:func:`hgtp_sumo.reproduce.paper_cases.run_cases`):

- hard merge: ``tactical`` does not merge (it passes the human in the right lane), ``hierarchical_3d``
  merges ahead of her;
- overtaking: ``tactical`` stays behind, ``hierarchical_3d`` ends ahead of her in her lane;
- no collisions anywhere.

The runs are the *raw* planners (safety envelope off), as in the paper; each case also runs with
the envelope on, which must keep the headline outcome and have no collision.

These assert what the paper says *where ours agrees with it* (see ``report.md`` of
``hgtp-sumo reproduce`` for the rows where it does not). Beside the headline outcomes, each run's
metrics are compared with ``golden.json`` within the tolerances of :data:`TOLERANCES`.

Refreshing the golden metrics (on purpose, after a deliberate planner change; review the diff)::

    HGTP_REFRESH_GOLDEN=1 python -m pytest tests/regression

That rewrites ``tests/regression/golden.json`` from this run (the headline assertions still apply).

Determinism: the planners have wall-clock replan deadlines; on an overloaded machine a replan can
miss its deadline and take the safe fallback, which changes the trajectory. Every failure message
says how many fallbacks the run had; a nonzero count means "rerun on a quieter machine", not
"the planner regressed". Do not refresh the golden file from a run with fallbacks.
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

import pytest

from hgtp_sumo.reproduce.paper import BetaSwitch
from hgtp_sumo.reproduce.paper_cases import CaseResult, matrix_case, render_report, run_cases

GOLDEN = Path(__file__).with_name("golden.json")
REFRESH = os.environ.get("HGTP_REFRESH_GOLDEN", "") == "1"

#: (scenario, ego) -> accepted outcome kinds (hgtp_sumo.metrics.outcomes) -- the paper's headline.
HEADLINE: dict[tuple[str, str], tuple[str, ...]] = {
    ("hard_merge", "tactical"): ("passed_not_merged",),
    ("hard_merge", "hierarchical_3d"): ("merged_ahead",),
    ("overtaking", "tactical"): ("stayed_behind",),
    ("overtaking", "hierarchical_3d"): ("overtook_merged_back",),
}

#: Absolute tolerances of the golden comparison (SI units of each metric).
TOLERANCES: dict[str, float] = {
    "success_time_s": 0.5,
    "lane_change_times_s": 0.5,
    "final_lead_m": 4.0,
    "max_speed_mps": 1.0,
    "min_gap_m": 0.75,
    "min_ttc_s": 0.5,
}
_EXACT = ("kind", "success", "collision", "lane_changes")


def _key(scenario: str, ego: str) -> str:
    return f"{scenario}/{ego}"


@pytest.fixture(scope="module")
def results(tmp_path_factory) -> dict[str, CaseResult]:
    case_list = tuple(matrix_case(s, e) for s, e in HEADLINE)
    out = tmp_path_factory.mktemp("regression")
    res = run_cases(case_list, out, workers=2, progress=False).results
    by_key = {_key(c.scenario, c.ego): res[c.key] for c in case_list}
    if REFRESH:
        GOLDEN.write_text(json.dumps({k: _golden_entry(r) for k, r in sorted(by_key.items())}, indent=2) + "\n")
    return by_key


def _golden_entry(r: CaseResult) -> dict:
    o = r.outcome
    assert o is not None, f"{r.case.key}: run {r.status}: {r.reason}"
    return {
        "kind": o.kind, "success": o.success, "collision": o.collision, "lane_changes": len(o.lane_change_times_s),
        "lane_change_times_s": list(o.lane_change_times_s), "success_time_s": o.success_time_s,
        "final_lead_m": o.final_gap_m, "max_speed_mps": o.max_speed_mps,
        "min_gap_m": o.min_gap_m if math.isfinite(o.min_gap_m) else None,
        "min_ttc_s": o.min_ttc_s if math.isfinite(o.min_ttc_s) else None,
        "fallback_count": o.fallback_count, "trajectory_hash": r.metrics.trajectory_hash,
    }


def _context(r: CaseResult) -> str:
    o = r.outcome
    fb = o.fallback_count if o else "?"
    p95 = f"{o.replan_p95_ms:.1f}" if o else "?"
    hint = (" -- nonzero: replans missed their deadline on this machine, which can change the trajectory; "
            "rerun when the machine is quiet before blaming the planner" if isinstance(fb, int) and fb else "")
    return f"[{r.case.key}: fallbacks {fb}, ego replan p95 {p95} ms{hint}; run folder {r.run_dir}]"


@pytest.mark.parametrize("scenario,ego", list(HEADLINE))
def test_headline_outcome(results, scenario, ego):
    r = results[_key(scenario, ego)]
    assert r.status == "ok" and r.outcome is not None, f"run {r.status}: {r.reason} {_context(r)}"
    o = r.outcome
    assert not o.collision, f"collision (min gap {o.min_gap_m:.2f} m) {_context(r)}"
    assert o.kind in HEADLINE[(scenario, ego)], (
        f"expected {HEADLINE[(scenario, ego)]}, measured {o.kind} (lane changes {o.lane_change_times_s}, "
        f"final gap {o.final_gap_m:.1f} m) {_context(r)}")
    if ego == "tactical" and scenario == "hard_merge":
        assert not o.success and o.final_lane == 0, f"tactical merged in the hard merge {_context(r)}"


@pytest.mark.parametrize("scenario,ego", list(HEADLINE))
def test_headline_outcome_holds_behind_the_safety_envelope(results, scenario, ego):
    """Each case also ran with the safety envelope on (the default): no collision, the same headline
    outcome, and its interventions are recorded (the raw runs above are the paper's numbers)."""
    r = results[_key(scenario, ego)]
    env = r.envelope
    assert env is not None and env.status == "ok" and env.outcome is not None, f"envelope run {env} {_context(r)}"
    assert not env.outcome.collision, f"collision with the envelope on {_context(r)}"
    assert env.outcome.kind in HEADLINE[(scenario, ego)], f"with the envelope: {env.outcome.kind} {_context(r)}"
    assert (env.interventions == 0) == (env.first_time_s is None)
    # the raw run never records an intervention
    assert r.metrics.safety.enabled is False and r.metrics.safety.intervention_steps == 0


@pytest.mark.parametrize("scenario,ego", list(HEADLINE))
def test_golden_metrics(results, scenario, ego):
    key = _key(scenario, ego)
    r = results[key]
    assert r.outcome is not None, f"run {r.status}: {r.reason} {_context(r)}"
    golden = json.loads(GOLDEN.read_text())
    assert key in golden, f"{key} missing from {GOLDEN}; refresh with HGTP_REFRESH_GOLDEN=1"
    want, got = golden[key], _golden_entry(r)
    problems = []
    for name in _EXACT:
        if got[name] != want[name]:
            problems.append(f"{name}: {got[name]!r} != golden {want[name]!r}")
    for name, tol in TOLERANCES.items():
        a, b = got[name], want[name]
        if isinstance(b, list):
            if len(a) != len(b) or any(abs(x - y) > tol for x, y in zip(a, b)):
                problems.append(f"{name}: {a} vs golden {b} (tol {tol})")
        elif (a is None) != (b is None) or (a is not None and abs(a - b) > tol):
            problems.append(f"{name}: {a} vs golden {b} (tol {tol})")
    assert not problems, "; ".join(problems) + f" {_context(r)} (refresh on purpose: HGTP_REFRESH_GOLDEN=1)"


def test_report_renders_the_regression_rows(results, tmp_path):
    """The report of these runs has one row per run, the paper's expectation and a mark beside it."""
    rows = tuple(results[_key(s, e)] for s, e in HEADLINE)
    text = render_report(rows, {}, {}, BetaSwitch(None, None, None, True), rows[0].run_dir.parents[1], quick=True,
                         wall_s=1.0, batch_wall_s=1.0, workers=2)
    table = [line for line in text.splitlines() if line.startswith("| hard_merge") or line.startswith("| overtaking")]
    assert len(table) == 4
    for r, line in zip(rows, table):
        assert r.case.ego in line and r.verdict is not None
        assert r.verdict.expected in line and f"| {r.verdict.mark} |" in line


def test_value_snapshots_of_a_hierarchical_run(results, tmp_path):
    """The report's strategic-value figure is drawn from a run folder (its resolved config names
    the table); a failure here would only be a warning inside ``reproduce``."""
    from hgtp_sumo.reproduce.paper_cases import value_snapshots

    r = results[_key("overtaking", "hierarchical_3d")]
    out = value_snapshots(r.run_dir, r.outcome, tmp_path / "value.png")
    assert out.is_file() and out.stat().st_size > 10_000
