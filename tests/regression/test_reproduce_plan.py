"""The reproduce plan covers every row of the paper's expectations, quick and full; the value
snapshot picture is drawn from plain arrays and rejects inconsistent shapes."""

from __future__ import annotations

import numpy as np
import pytest

from hgtp_sumo.config import load_scenario
from hgtp_sumo.reproduce.paper import PAPER
from hgtp_sumo.metrics.value_snapshots import plot_value_snapshots
from hgtp_sumo.reproduce.paper_cases import BETAS_QUICK, SCENARIO_DIR, cases


@pytest.mark.parametrize("quick", [True, False])
def test_every_paper_row_has_a_case(quick):
    cs = cases(quick)
    covered = {(c.scenario, c.ego, c.variant) for c in cs if c.study in ("matrix", "slow_human", "influence")
               and c.human in ("optimizer", "scripted")}
    assert set(PAPER) <= covered, set(PAPER) - covered
    betas = sorted(c.beta for c in cs if c.study == "beta")
    assert min(betas) < 0.3 and 1.0 in betas and (len(betas) == len(BETAS_QUICK)) == quick
    assert len({c.key for c in cs}) == len(cs)


def test_overrides_keep_the_authors_starts():
    """Every case validates, and only drivers change: starts, timing and success stay the file's."""
    for c in cases(True):
        base = load_scenario(SCENARIO_DIR / f"{c.scenario}.yaml").config
        sc = load_scenario(SCENARIO_DIR / f"{c.scenario}.yaml", c.overrides).config
        assert sc.ego.driver.type == c.ego
        assert (sc.ego.start, [h.start for h in sc.humans], sc.simulation, sc.success) == \
            (base.ego.start, [h.start for h in base.humans], base.simulation, base.success)
        if c.study == "beta":
            assert sc.ego.driver.strategic.beta == c.beta
        if c.variant == "influence":
            assert sc.ego.driver.tactical.solver.influence is True


def test_value_snapshots_png(tmp_path):
    xs, ds = np.linspace(-40, 40, 81), np.linspace(-1.85, 5.55, 21)
    vals = np.add.outer(np.zeros(2), np.add.outer(ds, xs))  # (2, nd, ns)
    ego = np.array([[180.0, 3.7, 0.0, 32.0], [260.0, 0.0, 0.02, 36.0]])  # 2nd: outside the window
    hum = np.array([[200.0, 3.7, 0.0, 32.0], [210.0, 3.7, 0.0, 32.0]])
    out = plot_value_snapshots(tmp_path / "v.png", [0.0, 3.0], xs, ds, vals, ego, hum, (4.5, 4.5), (1.8, 1.8),
                               (0.0, 3.7), (3.7, 3.7), title="test")
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    with pytest.raises(ValueError, match="values must have shape"):
        plot_value_snapshots(tmp_path / "w.png", [0.0], xs, ds, vals, ego[:1], hum[:1], (4.5, 4.5), (1.8, 1.8),
                             (0.0, 3.7), (3.7, 3.7))


def test_select_cases_by_key_pattern():
    from hgtp_sumo.reproduce.paper_cases import UnknownCases, cases, select_cases

    all_cases = cases(quick=True)
    picked = select_cases(all_cases, "matrix/overtaking/hierarchical_3d/*")
    assert picked and all(c.key.startswith("matrix/overtaking/hierarchical_3d/") for c in picked)
    assert len(select_cases(all_cases, "matrix/overtaking/*,beta/*")) > len(picked)
    assert select_cases(all_cases, None) == all_cases
    with pytest.raises(UnknownCases, match="matches no case"):
        select_cases(all_cases, "matrix/nowhere/*")
