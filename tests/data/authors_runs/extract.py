"""Extract the authors' 112 logged case-study runs into ``hgtp_sumo/reproduce/authors_runs.json`` (SI units, our road frame).

Reads ``assets/data/interaction_data/{all_case_studies,follower_studies}/*/{config,interaction_data}.pickle``
from a checkout of ``shermanluo/personalDriving`` (the folder given as the first argument) and
writes that file (package data, read by ``hgtp-sumo reproduce --authors-runs``): per run its settings in this package's vocabulary and
both cars' logged trajectories, every 0.1 s step, rounded (1 mm, 0.1 mrad, 1 mm/s).

The authors' log (``visualize.save_interaction_data``): ``interaction_data[car][step]`` with car 0
the robot, car 1 the human (``world.cars = [robot_car, human_car]``) and each sample
``(time, x0, plan, [prediction of the other car,] tactical reward[, strategic value])``; ``x0`` =
``[lateral, longitudinal, heading, speed]`` *before* the step's control is applied, ``plan[0]`` the
control applied (``[steer, accel]``). Their frame: lateral axis + right, left-lane centre at 0,
right-lane centre at +0.13; heading pi/2 along the road; lengths in vis units of 28.46 m
(``constants.METERS_TO_VIS = 0.13 / 3.7``). Ours (:func:`authors_to_road`): ``d = 3.7 - 28.46 x``
(+ left, right-lane centre 0), ``s = S_HUMAN0 + 28.46 (y - y_human(0))`` (the human starts at
s = 200 m, as in ``scenarios/*.yaml``), heading ``psi = theta - pi/2`` (CCW = left in both),
speeds and accelerations x 28.46; steering angles are angles (unchanged).

Two settings come from their code, not from the pickles (the same at every commit of theirs):
the robot's model of the human is initialised with the robot's ``INIT_PLAN_SCHEME``
(``ego_model_of_human_init``) and bounded by ``HIERARCHICAL_HUMAN_CONTROL_BOUNDS``
(``control_bounds.ego_model_of_human``); both nested solves run scipy's ``fmin_l_bfgs_b`` with its
defaults (the logged ``NESTEDMAX_MAXITER_INNER`` is never passed on).

The pickles hold only builtins and numpy objects (the car objects appear as their ``repr``
strings); they are read with an unpickler that refuses every other class.

Run: ``python tests/data/authors_runs/extract.py /path/to/personalDriving``
"""

from __future__ import annotations

import json
import math
import pickle
import sys
from pathlib import Path

import numpy as np

M_PER_UNIT = 3.7 / 0.13  # 1 / constants.METERS_TO_VIS
LEFT_LANE_D_M = 3.7  # the authors' lateral 0 (left lane centre) in our frame
S_HUMAN0_M = 200.0  # the human's start in scenarios/*.yaml
STUDIES = ("all_case_studies", "follower_studies")
SCENARIOS = {"easy_merging": "easy_merge", "hard_merging": "hard_merge", "overtaking": "overtaking",
             "far_overtaking": "far_overtaking"}
HUMANS = {"car.SimpleOptimizerCar": "optimizer", "car.FollowerCar": "follower"}
SOURCE = "shermanluo/personalDriving@5e80bb7"


#: Their ``constants.HIERARCHICAL_HUMAN_CONTROL_BOUNDS`` (vis units; the same at every commit): the
#: bounds of the human model inside the robot's nested solve (``NestedMaximizer.maximize_inner``
#: overrides its ``bounds`` argument with them), whatever the cars' own bounds.
MODEL_OF_HUMAN_BOUNDS = [(-0.104, 0.104), (-0.0878, 0.0878)]


class _SafeUnpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str):
        if module.split(".")[0] in ("numpy", "copy_reg", "copyreg", "__builtin__", "builtins"):
            return super().find_class(module, name)
        raise pickle.UnpicklingError(f"refusing to load {module}.{name}")


def load_pickle(path: Path):
    with open(path, "rb") as f:
        return _SafeUnpickler(f, encoding="latin1").load()


def authors_to_road(state: np.ndarray, y_human0: float) -> np.ndarray:
    """(T, 4) authors' ``[x, y, theta, v]`` (vis units) -> ours ``[s, d, psi, v]`` (m, rad, m/s)."""
    a = np.asarray(state, dtype=np.float64)
    out = np.empty_like(a)
    out[:, 0] = S_HUMAN0_M + M_PER_UNIT * (a[:, 1] - y_human0)
    out[:, 1] = LEFT_LANE_D_M - M_PER_UNIT * a[:, 0]
    out[:, 2] = a[:, 2] - math.pi / 2
    out[:, 3] = M_PER_UNIT * a[:, 3]
    return out


def _car_rewards(r: dict) -> dict:
    """One of the authors' reward dicts -> our ``CarRewardConfig`` vocabulary (+ what has no key)."""
    w_left, w_right = r["w_lanes"]
    return {
        "lane": 1.0, "lane_gains": [float(w_right), float(w_left)],
        "edge": float(r["w_fences"][0]),
        "speed_per_mps2": float(r["w_speed"]) / M_PER_UNIT**2,
        "goal_speed_mps": round(float(r["speed"]) * M_PER_UNIT, 6),
        "other_car": float(r["w_other_car_trajs"][0]),
        "behind": 0.0 if r["fine_behind"] else float(r["w_behind"]),
        "control": float(r["w_control"]),
        "bounded_control": float(r["w_bounded_control"]),  # no key of ours: box bounds instead
    }


def _bounds(b) -> dict:
    (s_lo, s_hi), (a_lo, a_hi) = b
    return {"steer_min_rad": float(s_lo), "steer_max_rad": float(s_hi),
            "accel_min_mps2": round(float(a_lo) * M_PER_UNIT, 6), "accel_max_mps2": round(float(a_hi) * M_PER_UNIT, 6)}


def _name_parts(name: str) -> dict:
    """What the run's folder name claims (``<kind>_<init>_no_hessian_<scenario>_vs_<human>``)."""
    kind = "3d" if name.startswith("3d_") else "4d" if name.startswith("4d_") else name.split("_")[0]
    scen = next(k for k in sorted(SCENARIOS, key=len, reverse=True) if f"_{k}_vs_" in name)
    return {"kind": kind, "scenario": SCENARIOS[scen]}


def extract_run(folder: Path) -> dict:
    cfg = load_pickle(folder / "config.pickle")
    data = load_pickle(folder / "interaction_data.pickle")
    c = cfg["config"]
    cars = cfg["world"]["cars"]
    by_name = {v["name"]: (k, v) for k, v in cars.items()}
    rkey, rcar = by_name["robot"]
    hkey, hcar = by_name["human"]
    rcls, hcls = rkey.split()[0].lstrip("<"), hkey.split()[0].lstrip("<")
    horizon = int(c["HORIZON"])
    if rcls == "car.HierarchicalCar":
        planner = f"hierarchical_{int(c['STRAT_DIM'])}d"
    elif rcls == "car.NestedCar":
        planner = "tactical_long" if horizon > 5 else "tactical"
    else:
        raise ValueError(f"{folder.name}: unexpected robot class {rcls}")
    robot, human = data
    n = len(robot)
    if len(human) != n:
        raise ValueError(f"{folder.name}: {n} robot samples vs {len(human)} human samples")
    t = np.round([float(s[0]) for s in robot], 6)
    xr = np.array([s[1] for s in robot], dtype=np.float64)
    xh = np.array([s[1] for s in human], dtype=np.float64)
    ur = np.array([np.asarray(s[2][0], dtype=np.float64) for s in robot])
    uh = np.array([np.asarray(s[2][0], dtype=np.float64) for s in human])
    y_h0 = float(xh[0, 1])
    ego, hum = authors_to_road(xr, y_h0), authors_to_road(xh, y_h0)
    claims = _name_parts(folder.name)
    rr = cfg["rewards"][rkey]
    hr = cfg["rewards"][hkey]
    name_kind = {"3d": "hierarchical_3d", "4d": "hierarchical_4d", "long": "tactical_long", "short": "tactical"}[claims["kind"]]
    notes = []
    if name_kind != planner:
        notes.append(f"folder name says {name_kind} but the logged config has {rcls} with HORIZON = {horizon}")
    strat = rr.get("strat_val")

    def car(x: np.ndarray, u: np.ndarray) -> dict:
        return {"s_m": np.round(x[:, 0], 3).tolist(), "d_m": np.round(x[:, 1], 3).tolist(),
                "heading_rad": np.round(x[:, 2], 4).tolist(), "speed_mps": np.round(x[:, 3], 3).tolist(),
                "steer_rad": np.round(u[:, 0], 5).tolist(), "accel_mps2": np.round(u[:, 1] * M_PER_UNIT, 3).tolist()}

    return {
        "id": f"{folder.parent.name}/{folder.name}",
        "study": folder.parent.name,
        "scenario": claims["scenario"],
        "planner": planner,
        "robot_class": rcls,
        "human_class": hcls,
        "human": HUMANS[hcls],
        "horizon_steps": horizon,
        "ego_init": c["INIT_PLAN_SCHEME"]["robot"],
        "human_init": c["INIT_PLAN_SCHEME"]["human"],
        # Their NestedMaximizer (create_get_init_plans_fn) initialises its model of the human with
        # the robot's scheme (INIT_PLAN_SCHEME["human"] is the human car's own, unused by
        # SimpleOptimizerCar); schemes of three plans give 3 x 3 solves.
        "ego_model_of_human_init": c["INIT_PLAN_SCHEME"]["robot"],
        "beta": float(c["HUMAN_BETA"]),
        "strategic_dim": int(strat["dim"]) if (strat and planner.startswith("hierarchical")) else None,
        "strategic_scale": float(c["STRATEGIC_VALUE_SCALE"]) if planner.startswith("hierarchical") else None,
        "strategic_table": str(strat["mat_name"]) if (strat and planner.startswith("hierarchical")) else None,
        "second_order": bool(c["USE_SECOND_ORDER"]),
        "opt_timeout_s": None if math.isinf(float(c["OPT_TIMEOUT"])) else float(c["OPT_TIMEOUT"]),
        "nested_inner_max_iter": int(c["NESTEDMAX_MAXITER_INNER"]),
        "dt_s": float(rcar["dt"]),
        "steps": n,
        "duration_s": round(float(t[-1]), 6),
        "control_bounds": {"ego": _bounds(rcar["bounds"]), "human": _bounds(hcar["bounds"]),
                           "ego_model_of_human": _bounds(MODEL_OF_HUMAN_BOUNDS)},
        "rewards": {"ego": _car_rewards(rr["reward"]), "ego_model_of_human": _car_rewards(rr["reward_h"]),
                    "human": _car_rewards(hr["reward"])},
        "notes": notes,
        "time_s": t.tolist(),
        "trajectories": {"ego": car(ego, ur), "human": car(hum, uh)},
    }


def main(argv: list[str]) -> int:
    if len(argv) < 2:
        print(__doc__)
        return 2
    root = Path(argv[1]) / "assets" / "data" / "interaction_data"
    runs = []
    for study in STUDIES:
        for folder in sorted((root / study).iterdir()):
            if (folder / "interaction_data.pickle").is_file():
                runs.append(extract_run(folder))
    out = Path(__file__).resolve().parents[3] / "hgtp_sumo" / "reproduce" / "authors_runs.json"
    doc = {"source": SOURCE, "frame": "s along the road (human starts at 200 m), d from the right-lane centre, + left; SI",
           "m_per_vis_unit": M_PER_UNIT, "runs": runs}
    out.write_text(json.dumps(doc, separators=(",", ":")) + "\n")
    print(f"{out}: {len(runs)} runs, {out.stat().st_size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
