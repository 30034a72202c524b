"""``policy_rollout`` / ``hgtp-sumo table rollout``: the strategic policy applied to the game's dynamics."""

from __future__ import annotations

import numpy as np
import pytest

from hgtp_sumo.cli import main
from hgtp_sumo.strategic.game import step_state
from hgtp_sumo.strategic.rollout import policy_rollout
from hgtp_sumo.strategic.solve import solve


@pytest.mark.parametrize("human", ["keep", "likely"])
def test_rollout_follows_the_table_policy_and_the_game_dynamics(small_4d, human):
    table = solve(small_4d())
    cfg = table.config
    r = policy_rollout(table, np.array([-12.0, 3.0, 3.7, 1.0]), steps=5, human=human)
    assert r.states.shape == (6, 4) and r.leader_actions.shape == (5, 2)
    for k in range(5):
        s = r.states[k]
        i = table.leader_action(s)
        np.testing.assert_array_equal(r.leader_actions[k], table.leader_actions[i])
        likely = table.follower_actions[int(np.argmax(table.follower_action_probs(s, i)))]
        np.testing.assert_array_equal(r.human_likely[k], likely)
        h = likely if human == "likely" else np.zeros(2)
        np.testing.assert_array_equal(r.human_actions[k], h)
        nxt = step_state(s, r.leader_actions[k], h, cfg.dt_s, cfg.alpha_per_s, cfg.position_update == "trapezoid")
        np.testing.assert_allclose(r.states[k + 1], nxt, rtol=0, atol=1e-12)
    if human == "keep":  # she keeps her lane
        assert np.all(r.states[:, 2] == 3.7)


def test_rollout_3d_keeps_three_axes(small_3d):
    table = solve(small_3d())
    r = policy_rollout(table, np.array([-10.0, 0.0, 2.0]), steps=3)
    assert r.states.shape == (4, 3) and np.all(np.isfinite(r.states))
    assert len(r.text().splitlines()) == 1 + 4
    with pytest.raises(ValueError, match="human"):
        policy_rollout(table, np.array([-10.0, 0.0, 2.0]), steps=3, human="brake")
    with pytest.raises(ValueError, match="state"):
        policy_rollout(table, np.array([-10.0, 0.0]), steps=3)


def test_table_rollout_cli(tmp_path, capsys):
    small = ["--set", "x_rel_axis.n=7", "--set", "d_leader_axis.n=5", "--set", "v_rel_axis.n=4", "--set", "horizon_steps=2"]
    assert main(["table", "build", "--dim", "3", "--cache-dir", str(tmp_path), *small]) == 0
    path = capsys.readouterr().out.strip()
    assert main(["table", "rollout", path, "--state", "x_rel=-15,d_ego=3.7,v_rel=0", "--steps", "4"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert lines[0].split()[:4] == ["t_s", "x_rel_m", "d_leader_m", "v_rel_mps"] and len(lines) == 6
    assert [float(v) for v in lines[1].split()[:4]] == [0.0, -15.0, 3.7, 0.0]
    # bad input: one line naming the option and the key, exit code 2
    assert main(["table", "rollout", path, "--state", "x_rel=-15,d_ego=3.7"]) == 2
    assert "v_rel" in capsys.readouterr().err
    assert main(["table", "rollout", path, "--state", "x_rel=-15,d_ego=3.7,d_human=3.7,v_rel=0"]) == 2
    assert "d_human" in capsys.readouterr().err
    assert main(["table", "rollout", path, "--state", "x_rel=abc,d_ego=3.7,v_rel=0"]) == 2
    assert "x_rel" in capsys.readouterr().err
    assert main(["table", "rollout", path, "--state", "x_rel=-15,d_ego=3.7,v_rel=0", "--steps", "0"]) == 2
    assert "steps" in capsys.readouterr().err
