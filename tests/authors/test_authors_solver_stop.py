"""Why the authors' runs are solved with ``solver.ftol = 1e-10`` (``authors_runs.Mapping.ftol``).

From the start of their 3D overtaking run (their settings, our planner; no SUMO), the nested
solve with our default relative stop (1e-8, ~5.5e-5 absolute against ~5500 of terminal value)
stops at the zero-acceleration start, although their executed first plan (+1.16 m/s^2) scores
higher in our own objective; with 1e-10 it accelerates as theirs did."""

import numpy as np
import pytest

from hgtp_sumo.reproduce.authors_data import Mapping, load_authors_runs, overrides_for, scenario_file
from hgtp_sumo.config import load_scenario
from hgtp_sumo.strategic.cache import get_or_build
from hgtp_sumo.tactical.planner import TacticalPlanner
from hgtp_sumo.tactical.problem import FOLLOWER, LEADER, TerminalValue
from hgtp_sumo.tactical.solve import best_response

RUN = "all_case_studies/3d_strat_val_prev_opt_no_hessian_overtaking_vs_simple_optimizer_car"
#: Their logged first plan (vis units; ``interaction_data[0][0][2]``): steering [rad], accel [unit/s^2].
THEIR_PLAN = np.array([[-0.0149, -0.0103, -0.0064, -0.0030, 0.0], [0.0409, 0.0330, 0.0256, 0.0186, 0.0116]]).T


@pytest.fixture(scope="module")
def setup(road):
    run = {r.id: r for r in load_authors_runs()}[RUN]

    def planner(ftol):
        drv = load_scenario(scenario_file(run), overrides_for(run, mapping=Mapping(ftol=ftol))).config.ego.driver
        return TacticalPlanner(drv.tactical, road, TerminalValue.from_table(get_or_build(drv.strategic)))

    return run, planner


def test_the_default_stop_leaves_the_nested_solve_at_its_start(setup):
    run, planner = setup
    x_e, x_h = run.ego.states()[0], run.human_log.states()[0]
    p = planner(None)  # our 1e-8
    r = p.plan(x_e, x_h)
    assert np.max(np.abs(r.leader_controls[:, 1])) < 0.1  # ~zero acceleration (prev_opt starts at 0)
    # their executed plan, with the human's best response to it, scores higher in our objective
    theirs = THEIR_PLAN.copy()
    theirs[:, 1] *= 3.7 / 0.13
    xL, xF = p._states(x_e, x_h)
    br = best_response(p.problem, FOLLOWER, xL, xF, r.follower_controls, theirs, max_iter=500, ftol=1e-12, gtol=1e-9)
    v_theirs = p.problem.evaluate(LEADER, xL, theirs, xF, br.controls).value
    assert v_theirs > r.objective + 0.03
    q = planner(1e-10).plan(x_e, x_h)
    assert q.leader_controls[0, 1] > 1.0  # theirs: 1.16 m/s^2
    assert q.objective > v_theirs
    np.testing.assert_allclose(q.leader_controls[0, 0], theirs[0, 0], atol=2e-3)
