"""The authors' own 112 logged case-study runs (``shermanluo/personalDriving``), as data.

``hgtp_sumo/reproduce/authors_runs.json`` (package data) is written by ``tests/data/authors_runs/extract.py`` from a
checkout of the authors' repository (the only place their pickles and vis units are read); this
module reads it (:func:`load_authors_runs`), turns each run's settings into the ``--set``
overrides of one of our scenario files (:func:`overrides_for`) and its logged trajectories into
an :class:`~hgtp_sumo.types.EpisodeLog` (:func:`episode_log`), so that our metrics and outcome
classifier measure their runs exactly as they measure ours. Pure functions and file reading;
no SUMO.

Settings mapping (ours <- theirs). Planner: ``HierarchicalCar`` with ``STRAT_DIM`` 3 / 4 ->
``hierarchical_3d`` / ``hierarchical_4d`` (presets ``paper_3d``/``paper_4d``, their beta);
``NestedCar`` -> ``tactical`` (M = 5) or ``tactical_long`` (M > 5), with their ``HORIZON``.
Both solve the game in the nested form (``solver.method: nested``: their ``NestedMaximizer``),
executing the best initialisation's optimum (``solver.keep: best``; read literally, their
``NestedMaximizer.maximize`` returns its loop variable ``opt_r`` -- the *last* initialisation's
optimum -- but their own logs are reproduced far better by the best one: on the 48 runs with
several initialisations, outcome class 47 vs 41 of 48 and median RMS of the AV 3.5 vs 12.2 m;
``reproduce --authors-runs`` re-runs them with ``keep: last`` as its diagnostic), without the
second-order (influence) term (``USE_SECOND_ORDER = False`` in every run), and their
``OPT_TIMEOUT = inf`` becomes a 10 s replan deadline (never reached; ours falls back past it).
Initialisations: the ego's ``INIT_PLAN_SCHEME`` -> ``solver.inits: [<scheme>]`` and, as in
their ``NestedMaximizer`` (which takes the robot's scheme for both plans), also
``solver.follower_init: <scheme>`` for the ego's model of the human (``lsr``: 3 x 3 solves, the
best kept); their logged ``INIT_PLAN_SCHEME["human"]`` is the human car's own and unused by
their ``SimpleOptimizerCar``, which starts her own solve from her previous plan (ours:
``respond_inits: [previous]``) over the same horizon. Their model of the human inside the game is
bounded by ``HIERARCHICAL_HUMAN_CONTROL_BOUNDS`` (steering +-0.104 rad, acceleration +-2.5 m/s^2;
``tactical.follower_bounds``), not by the cars' bounds. Solver stop: see :class:`Mapping`
(``ftol``). Human: ``SimpleOptimizerCar`` -> ``optimizer``,
``FollowerCar`` -> ``follower``. Duration: their number of steps. Reward weights, goal speeds
and control bounds are those of the ``paper`` preset already (checked by the tests against the
extract) except their ``w_bounded_control = -50`` steering barrier, which we carry as a stiffer
quadratic steering penalty (:func:`steer_reference_rad`; it makes their cars steer ~10x less
than the ``paper`` preset's), and their control bounds are set per run (one run differs).
:data:`NOT_EXPRESSIBLE` lists what we cannot set.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..shipped import SCENARIOS

#: The extract of the authors' logged runs (package data; written by tests/data/authors_runs/extract.py).
DATA_PATH = Path(__file__).resolve().with_name("authors_runs.json")
SCENARIO_DIR = SCENARIOS
#: Their ``OPT_TIMEOUT = inf``: a replan deadline long enough never to be reached here.
DEADLINE_S = 10.0
#: Our lowest allowed braking bound (``VehicleModelConfig.accel_min_mps2``); one run of theirs had -20.
ACCEL_MIN_LIMIT_MPS2 = -15.0

#: Settings of the authors' runs that our planners cannot express (printed in the report).
NOT_EXPRESSIBLE: tuple[str, ...] = (
    "`w_bounded_control = -50` (their exponential steering barrier near the bounds): carried as its quadratic "
    "part (`steer_reference_rad`), which under-states it by up to 14 % at the bound",
    "their solver runs in vis units (scipy `fmin_l_bfgs_b`, defaults, Theano gradients); ours in SI with its "
    "own stop (`solver.ftol`, see `Mapping.ftol`): the same optimum is not reached along the same path",
    "their value tables are interpolated by Theano on their own grids; ours are re-solved by our DP "
    "(Spearman 0.999 / 0.99999 against theirs, `strategic/VALIDATION.md`)",
    "one run (`all_case_studies/long_prev_opt_no_hessian_easy_merging_vs_simple_optimizer_car`, M = 5) had "
    "bounds of +-0.173 rad and -20..+10 m/s^2; we set them, but braking is clipped to our limit of -15 m/s^2",
    "their cars move in their own Euler integrator; ours are placed in SUMO each step (same bicycle model and "
    "0.1 s step)",
)


@dataclass(frozen=True)
class CarLog:
    """One car's logged trajectory in SI and our road frame: arrays (T,)."""

    s_m: np.ndarray
    d_m: np.ndarray
    heading_rad: np.ndarray
    speed_mps: np.ndarray
    steer_rad: np.ndarray
    accel_mps2: np.ndarray

    def states(self) -> np.ndarray:
        """(T, 4) ``[s, d, heading, speed]``."""
        return np.stack([self.s_m, self.d_m, self.heading_rad, self.speed_mps], axis=1)


@dataclass(frozen=True)
class AuthorsRun:
    """One of the authors' runs: settings in our vocabulary and both cars' logs.

    ``id`` = ``<study>/<folder>``; ``planner`` one of our ego driver types; ``horizon_steps`` their
    ``HORIZON``; ``ego_init`` / ``human_init`` their logged ``INIT_PLAN_SCHEME`` of the robot and of
    the human car (the latter unused: their ``SimpleOptimizerCar`` starts from its plan, and the
    robot's model of the human takes the robot's scheme, ``ego_model_of_human_init``); ``human``
    our human driver type; ``duration_s`` = (steps - 1) dt;
    ``rewards`` per car (``ego``, ``ego_model_of_human``, ``human``) in ``CarRewardConfig`` names;
    ``control_bounds`` per car; ``notes``: where the folder name and the logged config disagree.
    """

    id: str
    study: str
    scenario: str
    planner: str
    horizon_steps: int
    ego_init: str
    human_init: str
    human: str
    #: The scheme of the robot's model of the human in its game (theirs: the robot's scheme).
    ego_model_of_human_init: str
    beta: float
    strategic_dim: int | None
    strategic_scale: float | None
    second_order: bool
    opt_timeout_s: float | None
    dt_s: float
    steps: int
    duration_s: float
    control_bounds: dict[str, dict[str, float]]
    rewards: dict[str, dict[str, Any]]
    notes: tuple[str, ...]
    time_s: np.ndarray
    ego: CarLog
    human_log: CarLog

    @property
    def config_name(self) -> str:
        """The planner configuration, e.g. ``hierarchical_4d/max_speed_prev_steer`` (M shown when
        not the type's usual 5 / 20)."""
        usual = 20 if self.planner == "tactical_long" else 5
        m = "" if self.horizon_steps == usual else f" (M = {self.horizon_steps})"
        return f"{self.planner}{m}/{self.ego_init}"

    @property
    def short_id(self) -> str:
        """``<scenario>/<config>/<human>``, unique over the 112 runs."""
        return f"{self.scenario}/{self.config_name}/{self.human}"


def _car(d: dict) -> CarLog:
    return CarLog(*(np.asarray(d[k], dtype=np.float64) for k in
                    ("s_m", "d_m", "heading_rad", "speed_mps", "steer_rad", "accel_mps2")))


def load_authors_runs(path: str | Path = DATA_PATH) -> tuple[AuthorsRun, ...]:
    """Every run of the extract at ``path`` (default: the committed one), in file order."""
    doc = json.loads(Path(path).read_text())
    out = []
    for r in doc["runs"]:
        out.append(AuthorsRun(
            id=r["id"], study=r["study"], scenario=r["scenario"], planner=r["planner"],
            horizon_steps=int(r["horizon_steps"]), ego_init=r["ego_init"], human_init=r["human_init"],
            human=r["human"], ego_model_of_human_init=r["ego_model_of_human_init"], beta=float(r["beta"]), strategic_dim=r["strategic_dim"],
            strategic_scale=r["strategic_scale"], second_order=bool(r["second_order"]),
            opt_timeout_s=r["opt_timeout_s"], dt_s=float(r["dt_s"]), steps=int(r["steps"]),
            duration_s=float(r["duration_s"]), control_bounds=r["control_bounds"], rewards=r["rewards"],
            notes=tuple(r["notes"]), time_s=np.asarray(r["time_s"], dtype=np.float64),
            ego=_car(r["trajectories"]["ego"]), human_log=_car(r["trajectories"]["human"])))
    return tuple(out)


def scenario_file(run: AuthorsRun) -> Path:
    """Our scenario file with the same start (``scenarios/<scenario>.yaml``)."""
    return SCENARIO_DIR / f"{run.scenario}.yaml"


#: Width [rad] of their ``feature.bounded_control`` barrier.
BOUNDED_CONTROL_WIDTH_RAD = 0.05


def steer_reference_rad(w_control: float, w_bounded: float, steer_bound_rad: float,
                        width_rad: float = BOUNDED_CONTROL_WIDTH_RAD, match: str = "curvature") -> float:
    """Our ``control_ref_steer_rad`` that carries their two steering penalties in one quadratic.

    Theirs per step: ``w_control (delta / b)^2 + w_bounded (exp((delta - b)/w) + exp((-b - delta)/w))``
    (``feature.control`` + ``feature.bounded_control``; the latter returns inside its loop over the
    controls, so it penalises the steering only). The barrier is ``2 e^{-b/w} cosh(delta/w)``
    = const + ``e^{-b/w} / w^2 delta^2`` + O(delta^4); with b = 0.0867 rad, w = 0.05 rad and
    w_bounded = -50 that is -3534 delta^2, 266 times their -0.1 (delta/b)^2. Ours is
    ``control (delta / ref)^2`` with ``control = w_control``, so
    ``ref = sqrt(w_control / (w_control / b^2 + w_bounded e^{-b/w} / w^2))`` (the quadratic
    under-states the barrier by 14 % at the bound, where cosh(1.73) = 2.92 vs 2.50).

    ``match = "bound"``: the quadratic through the barrier's value at the bound instead (secant,
    ``k = 2 w_bounded e^{-b/w} (cosh(b/w) - 1) / b^2``; over-states it inside) -- the other end of
    what a quadratic can carry, for a diagnostic."""
    b, w = steer_bound_rad, width_rad
    if match == "curvature":
        k = w_bounded * math.exp(-b / w) / w**2
    elif match == "bound":
        k = 2.0 * w_bounded * math.exp(-b / w) * (math.cosh(b / w) - 1.0) / b**2
    else:
        raise ValueError(f"match: expected 'curvature' or 'bound', got {match!r}")
    return math.sqrt(w_control / (w_control / b**2 + k))


def _car_rewards(rewards: dict[str, Any], bounds: dict[str, float], match: str = "curvature") -> str:
    """Reward overrides of one car of ours: the steering penalty (:func:`steer_reference_rad`)
    and the acceleration scaling of their ``feature.control`` (``1 / CAR_CONTROL_BOUNDS[1][1]``)."""
    ref = steer_reference_rad(rewards["control"], rewards["bounded_control"], bounds["steer_max_rad"], match=match)
    return f"{{control_ref_steer_rad: {ref!r}, control_ref_accel_mps2: {bounds['accel_max_mps2']!r}}}"


@dataclass(frozen=True)
class Mapping:
    """How the settings of theirs that come from their *code* (not their pickles) are carried;
    the defaults are their code's, each field switches one back for a diagnostic run.

    - ``model_of_human_init``: ``ego`` -- the ego's model of the human starts from the ego's
      scheme (``solver.follower_init = ego_init``; their ``NestedMaximizer`` uses the robot's
      ``INIT_PLAN_SCHEME`` for both plans, 3 x 3 solves for ``lsr``); ``logged`` -- their logged
      ``INIT_PLAN_SCHEME["human"]`` (always ``prev_opt``; what the first extract used).
    - ``model_of_human_bounds``: bound the model of the human by their
      ``HIERARCHICAL_HUMAN_CONTROL_BOUNDS`` (``tactical.follower_bounds``); False: the car bounds.
    - ``max_iter`` / ``inner_max_iter``: L-BFGS iterations of the outer (AV) and inner (human)
      solves, and of the optimizer human's own solve (``max_iter``); None: our defaults (30 / 20);
      default 200 / 200. Theirs run scipy's ``fmin_l_bfgs_b`` to its default caps (15000, i.e.
      to convergence: the logged ``NESTEDMAX_MAXITER_INNER = 20`` is never passed on). On the 11
      runs that still disagreed with ``ftol`` 1e-10 at 30 / 20, 200 / 200 gave their class in 4.
    - ``ftol``: the relative-reduction stop of every L-BFGS solve (``solver.ftol``; None: ours,
      1e-8; default 1e-10). Theirs is ``factr = 1e7`` (2.2e-9), but their solve runs in vis units
      (an acceleration is a 28.46 times smaller number), so it takes other steps and runs on
      toward the optimum. The hierarchical objective carries ~5 x 1100 of terminal value, so a
      relative stop of 1e-8 is 5.5e-5 absolute: from the authors' 3D overtaking start our nested
      solve stopped after 7 iterations at the zero-acceleration start (objective 5506.514)
      while their executed plan (+1.16 m/s^2) scores 5506.586 in our own objective; with 1e-10
      it runs 26 iterations to +1.43 m/s^2 (5506.589), and the run overtakes as theirs did
      (RMS position difference of the AV 55 -> 3 m).
    """

    model_of_human_init: str = "ego"
    model_of_human_bounds: bool = True
    max_iter: int | None = 200
    inner_max_iter: int | None = 200
    ftol: float | None = 1e-10
    #: How their steering barrier becomes our quadratic (:func:`steer_reference_rad` ``match``).
    steer_barrier: str = "curvature"


#: The mapping of :func:`overrides_for` (their code's settings).
THEIRS = Mapping()


def _num(v: int | float) -> str:
    """A number as YAML reads it back (PyYAML wants ``1.0e-10``, not ``1e-10``)."""
    return str(v) if isinstance(v, int) else f"{float(v):.17e}"


def _bounds_yaml(b: dict[str, float]) -> str:
    return (f"{{steer_max_rad: {b['steer_max_rad']!r}, accel_min_mps2: {max(b['accel_min_mps2'], ACCEL_MIN_LIMIT_MPS2)!r}, "
            f"accel_max_mps2: {b['accel_max_mps2']!r}}}")


def _tactical(run: AuthorsRun, who: str, model_of_human: str, preset: str, solver: str,
              follower_bounds: dict[str, float] | None = None, match: str = "curvature") -> str:
    """The ``tactical:`` mapping of the ego (``who = ego``) or of the optimizer human."""
    b = run.control_bounds[who]
    own = _car_rewards(run.rewards[who], b, match)
    other = _car_rewards(run.rewards[model_of_human], b, match)
    cars = f"leader: {own}, follower: {other}" if who == "ego" else f"follower: {own}"
    fb = f", follower_bounds: {_bounds_yaml(follower_bounds)}" if follower_bounds is not None else ""
    return (f"{{preset: {preset}, horizon_steps: {run.horizon_steps}, solver: {solver}, "
            f"vehicle: {_bounds_yaml(b)}, {cars}{fb}}}")


def overrides_for(run: AuthorsRun, extra: tuple[str, ...] = (), mapping: Mapping = THEIRS) -> tuple[str, ...]:
    """``--set`` overrides that configure :func:`scenario_file` as the authors' run was (module
    docstring; ``mapping``: :class:`Mapping`); ``extra`` are appended (e.g. ``safety.enabled=false``)."""
    if mapping.model_of_human_init not in ("ego", "logged"):
        raise ValueError(f"model_of_human_init: expected 'ego' or 'logged', got {mapping.model_of_human_init!r}")
    preset = "paper_long" if run.planner == "tactical_long" else "paper"
    f_init = run.ego_model_of_human_init if mapping.model_of_human_init == "ego" else run.human_init
    iters = "".join(f", {k}: {_num(v)}" for k, v in (("max_iter", mapping.max_iter), ("inner_max_iter", mapping.inner_max_iter),
                                                     ("ftol", mapping.ftol)) if v is not None)
    solver = (f"{{method: nested, inits: [{run.ego_init}], follower_init: {f_init}, keep: best, "
              f"influence: {'true' if run.second_order else 'false'}, deadline_s: {DEADLINE_S}{iters}}}")
    fb = run.control_bounds["ego_model_of_human"] if mapping.model_of_human_bounds else None
    tac = _tactical(run, "ego", "ego_model_of_human", preset, solver, fb, mapping.steer_barrier)
    if run.planner.startswith("hierarchical"):
        strat = f", strategic: {{preset: paper_{run.planner[-2:]}, beta: {run.beta!r}}}"
    else:
        strat = ""
    ego = f"ego.driver={{type: {run.planner}, tactical: {tac}{strat}}}"
    if run.human == "optimizer":
        h_it = "".join(f", {k}: {_num(v)}" for k, v in (("max_iter", mapping.max_iter), ("ftol", mapping.ftol))
                       if v is not None)
        htac = _tactical(run, "human", "human", "paper", f"{{respond_inits: [previous], deadline_s: {DEADLINE_S}{h_it}}}",
                         match=mapping.steer_barrier)
        human = f"humans.0.driver={{type: optimizer, tactical: {htac}}}"
    else:
        human = "humans.0.driver={type: follower}"
    return (ego, human, f"simulation.duration_s={run.duration_s!r}") + tuple(extra)


def episode_log(run: AuthorsRun, *, lengths_m=(4.5, 4.5), widths_m=(1.8, 1.8),
                lane_centers_m=(0.0, 3.7), lane_widths_m=(3.7, 3.7)):
    """The authors' run as an :class:`~hgtp_sumo.types.EpisodeLog` (ego ``ego``, human ``human``;
    car sizes and lanes given, defaults those of our scenarios and net), for our metrics."""
    from ..types import EpisodeLog

    T = run.time_s.size
    states = np.stack([run.ego.states(), run.human_log.states()], axis=1)
    return EpisodeLog(
        scenario_name=f"authors:{run.id}", config_hash="authors", seed=0, dt_s=run.dt_s, ego_id="ego",
        vehicle_ids=("ego", "human"), lengths_m=np.asarray(lengths_m, dtype=float),
        widths_m=np.asarray(widths_m, dtype=float), lane_centers_m=tuple(lane_centers_m),
        lane_widths_m=tuple(lane_widths_m), time_s=run.time_s.copy(), states=states,
        present=np.ones((T, 2), dtype=bool),
        accel_mps2=np.stack([run.ego.accel_mps2, run.human_log.accel_mps2], axis=1),
        steer_rad=np.stack([run.ego.steer_rad, run.human_log.steer_rad], axis=1),
        replan_ms=np.full((T, 2), math.nan), fallback=np.zeros((T, 2), dtype=bool))


def rms_position_difference(t_a: np.ndarray, a: np.ndarray, t_b: np.ndarray, b: np.ndarray,
                            dt_s: float = 0.1) -> float:
    """RMS over the common steps of ``sqrt((s_a - s_b)^2 + (d_a - d_b)^2)`` [m]; ``a``, ``b`` are
    (T, >=2) ``[s, d, ...]`` at times ``t_a``, ``t_b`` [s] (matched on the ``dt_s`` grid). NaN when
    no step is common (:func:`hgtp_sumo.reproduce.agreement.trajectory_agreement`)."""
    from .agreement import trajectory_agreement

    return trajectory_agreement(t_a, a, t_b, b, dt_s).rms_m
