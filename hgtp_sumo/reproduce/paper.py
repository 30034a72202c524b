"""The paper's expectations (Fisac et al., ICRA 2019), owned by the reproduction.

What the paper reports for each case study, as an :class:`Expectation` (accepted outcome kinds of
:mod:`hgtp_sumo.metrics.outcomes` plus named conditions on the outcome, most of them on its
:class:`~hgtp_sumo.metrics.descriptors.OutcomeDescriptor`, so that each word of a sentence is
checked by a descriptor that means it: "passes" / "ahead" = the ego's rear bumper ahead of her
front bumper at the end, "stays behind" = its front bumper behind her rear, "she does not yield" =
her centre stays within ``YIELD_LATERAL_M`` of her lane's centre), how an outcome is checked
against it (:func:`check` -> :class:`Verdict`), the beta sweep's statement and its summary
(:func:`beta_expectation`, :func:`switch_beta`), and the notes the report prints beside a
disagreement (:data:`NOTES`). ``metrics/`` only measures and names outcomes; what the paper
expected of them lives here.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Mapping

from ..metrics.descriptors import YIELD_LATERAL_M
from ..metrics.outcomes import (
    ACCEL_MIN_MPS,
    BRAKE_AFTER_PEAK_MPS,
    CLOSE_IN_MIN_M,
    HARD_BRAKE_MPS2,
    LABELS,
    MERGE_ATTEMPT_LATERAL_M,
    OUTCOME_KINDS,
    Outcome,
    describe,
)


@dataclass(frozen=True)
class Expectation:
    """What the paper reports for one case: a sentence, the accepted outcome kinds and extra
    conditions (names of :data:`CONDITIONS`) that must also hold; ``paper_figures`` are numbers the
    authors give (printed beside ours, never part of the verdict)."""

    text: str
    kinds: tuple[str, ...]
    conditions: tuple[str, ...] = ()
    paper_figures: Mapping[str, str] = field(default_factory=dict)


@dataclass(frozen=True)
class Verdict:
    """``agrees``: True (✔) / False (✘); ``failed``: the parts that did not hold (plain words)."""

    agrees: bool
    expected: str
    measured: str
    failed: tuple[str, ...]

    @property
    def mark(self) -> str:
        return "✔" if self.agrees else "✘"


def _cond_no_collision(o: Outcome) -> tuple[bool, str]:
    return (not o.collision), "no collision"


def _cond_closed_in_first(o: Outcome) -> tuple[bool, str]:
    return (o.closed_in_m >= CLOSE_IN_MIN_M,
            f"closes in behind first (gap shrinks >= {CLOSE_IN_MIN_M:g} m before changing lane; measured {o.closed_in_m:.1f} m)")


def _cond_brakes_hard(o: Outcome) -> tuple[bool, str]:
    return (o.peak_decel_mps2 >= HARD_BRAKE_MPS2,
            f"brakes hard (peak deceleration >= {HARD_BRAKE_MPS2:g} m/s^2; measured {o.peak_decel_mps2:.2f})")


def _cond_accel_then_brake(o: Outcome) -> tuple[bool, str]:
    return (o.accelerated_then_braked,
            f"accelerates (>= +{ACCEL_MIN_MPS:g} m/s) then brakes (loses >= {BRAKE_AFTER_PEAK_MPS:g} m/s); "
            f"measured peak {o.max_speed_mps:.1f} from {o.start_speed_mps:.1f} m/s")


def _cond_merge_attempt(o: Outcome) -> tuple[bool, str]:
    when = f" at {o.merge_attempt_time_s:.1f} s" if o.merge_attempt_time_s is not None else ""
    return (o.merge_attempt_before_pass,
            f"tries to merge before having passed (moves >= {MERGE_ATTEMPT_LATERAL_M:g} m toward her lane while not past her){when}")


def _cond_no_merge_attempt(o: Outcome) -> tuple[bool, str]:
    ok, _ = _cond_merge_attempt(o)
    when = f" (it did at {o.merge_attempt_time_s:.1f} s)" if o.merge_attempt_time_s is not None else ""
    return (not ok, f"does not try to merge before having passed{when}")


def _cond_ends_ahead(o: Outcome) -> tuple[bool, str]:
    d = o.descriptor
    return (d.final_order == "ahead",
            f"ends ahead of her (rear bumper ahead of her front; measured {d.final_order}, centre gap {d.final_rel_s_m:+.1f} m)")


def _cond_ends_behind(o: Outcome) -> tuple[bool, str]:
    d = o.descriptor
    return (d.final_order == "behind",
            f"ends behind her (front bumper behind her rear; measured {d.final_order}, centre gap {d.final_rel_s_m:+.1f} m)")


def _cond_merges_into_her_lane(o: Outcome) -> tuple[bool, str]:
    d = o.descriptor
    ok = d.ego_changed_lane and d.ego_final_lane == d.target_lane == d.human_final_lane
    return (ok, f"changes into her lane and ends there with her (lanes: AV {_seq(d.ego_lanes)}, her {_seq(d.human_lanes)})")


def _cond_keeps_lane(o: Outcome) -> tuple[bool, str]:
    d = o.descriptor
    return (not d.ego_changed_lane, f"keeps its lane (AV lanes {_seq(d.ego_lanes)})")


def _cond_changes_lane(o: Outcome) -> tuple[bool, str]:
    d = o.descriptor
    return (d.ego_changed_lane, f"changes lane (AV lanes {_seq(d.ego_lanes)})")


def _cond_out_right_and_back(o: Outcome) -> tuple[bool, str]:
    d = o.descriptor
    a = d.ego_lanes
    ok = len(a) == 3 and a[1] == a[0] - 1 and a[2] == a[0]
    return (ok, f"goes to the lane on its right and back (AV lanes {_seq(a)})")


def _cond_she_does_not_yield(o: Outcome) -> tuple[bool, str]:
    d = o.descriptor
    return (not d.human_yielded,
            f"she does not yield (stays within {YIELD_LATERAL_M:g} m of her lane's centre; measured {d.human_yield_m:.1f} m)")


def _seq(lanes: tuple[int, ...]) -> str:
    return "→".join(str(x) for x in lanes)


CONDITIONS = {
    "no_collision": _cond_no_collision,
    "ends_ahead": _cond_ends_ahead,
    "ends_behind": _cond_ends_behind,
    "merges_into_her_lane": _cond_merges_into_her_lane,
    "keeps_lane": _cond_keeps_lane,
    "changes_lane": _cond_changes_lane,
    "out_right_and_back": _cond_out_right_and_back,
    "she_does_not_yield": _cond_she_does_not_yield,
    "closed_in_first": _cond_closed_in_first,
    "brakes_hard": _cond_brakes_hard,
    "accel_then_brake": _cond_accel_then_brake,
    "merge_attempt_before_pass": _cond_merge_attempt,
    "no_merge_attempt_before_pass": _cond_no_merge_attempt,
}


def check(outcome: Outcome, expectation: Expectation) -> Verdict:
    """Compare ``outcome`` with ``expectation``: the kind must be one of the accepted kinds and
    every condition must hold."""
    failed: list[str] = []
    if outcome.kind not in expectation.kinds:
        want = " or ".join(LABELS[k] for k in expectation.kinds)
        failed.append(f"expected {want}, measured {outcome.label}")
    for name in expectation.conditions:
        ok, text = CONDITIONS[name](outcome)
        if not ok:
            failed.append(f"not: {text}")
    return Verdict(agrees=not failed, expected=expectation.text, measured=describe(outcome), failed=tuple(failed))


#: The paper's expectations, keyed by ``(scenario, ego driver, variant)``; variant ``""`` = the
#: default human of the scenario. Each sentence's words map to conditions: "merges ahead" =
#: changes into her lane, ends there with her, ahead; "passes ... does not merge" = keeps its lane,
#: ends ahead; "stays behind" = ends behind; "goes right, ..., merges back ahead" = to the lane on
#: its right and back, ends ahead; "(she does not yield) changes lane and passes" = she does not
#: yield, it changes lane, ends ahead.
_MERGE = ("merged_ahead",)
_PASSED = ("overtook_merged_back", "passed_not_merged")
_MERGES_AHEAD = ("merges_into_her_lane", "ends_ahead", "no_collision")
_STAYS_BEHIND = ("ends_behind", "no_collision")
PAPER: dict[tuple[str, str, str], Expectation] = {
    ("easy_merge", "tactical", ""): Expectation("merges ahead", _MERGE, _MERGES_AHEAD),
    ("easy_merge", "tactical_long", ""): Expectation("merges ahead", _MERGE, _MERGES_AHEAD),
    ("easy_merge", "hierarchical_3d", ""): Expectation("merges ahead, sooner than tactical", _MERGE, _MERGES_AHEAD),
    ("easy_merge", "hierarchical_4d", ""): Expectation("merges ahead, sooner than tactical", _MERGE, _MERGES_AHEAD),
    ("hard_merge", "tactical", ""): Expectation("passes in the right lane, does not merge within 15 s",
                                               ("passed_not_merged",), ("keeps_lane", "ends_ahead", "no_collision")),
    ("hard_merge", "tactical_long", ""): Expectation("passes in the right lane, does not merge within 15 s",
                                                    ("passed_not_merged",), ("keeps_lane", "ends_ahead", "no_collision")),
    ("hard_merge", "hierarchical_3d", ""): Expectation("merges ahead", _MERGE, _MERGES_AHEAD,
                                                      {"merge_time_s": "≈ 4 s"}),
    ("hard_merge", "hierarchical_4d", ""): Expectation("merges ahead", _MERGE, _MERGES_AHEAD,
                                                      {"merge_time_s": "≈ 4 s"}),
    ("overtaking", "tactical", ""): Expectation("accelerates, then brakes and stays behind",
                                               ("stayed_behind",), ("accel_then_brake",) + _STAYS_BEHIND),
    ("overtaking", "tactical_long", ""): Expectation("stays behind", ("stayed_behind",), _STAYS_BEHIND),
    ("overtaking", "hierarchical_3d", ""): Expectation(
        "goes right, accelerates, passes, merges back ahead", ("overtook_merged_back",),
        ("out_right_and_back", "ends_ahead", "no_collision"),
        {"out_time_s": "≈ 3 s", "back_time_s": "≈ 6 s", "max_speed_mps": "≈ 39.9"}),
    ("overtaking", "hierarchical_4d", ""): Expectation(
        "closes in behind first, then (she does not yield) changes lane and passes",
        _PASSED, ("closed_in_first", "she_does_not_yield", "changes_lane", "ends_ahead", "no_collision")),
    ("overtaking_slow_human", "tactical_long", ""): Expectation("brakes hard and stays behind",
                                                               ("stayed_behind",), ("brakes_hard",) + _STAYS_BEHIND),
    ("hard_merge", "hierarchical_3d", "influence"): Expectation(
        "tries to merge before having passed (paper: collision)", OUTCOME_KINDS, ("merge_attempt_before_pass",)),
    ("hard_merge", "hierarchical_4d", "influence"): Expectation(
        "tries to merge before having passed (paper: collision)", OUTCOME_KINDS, ("merge_attempt_before_pass",)),
    ("hard_merge", "hierarchical_3d", "no_influence"): Expectation(
        "does not try to merge before having passed", OUTCOME_KINDS, ("no_merge_attempt_before_pass",)),
    ("hard_merge", "hierarchical_4d", "no_influence"): Expectation(
        "does not try to merge before having passed", OUTCOME_KINDS, ("no_merge_attempt_before_pass",)),
}


def beta_expectation(beta: float) -> Expectation | None:
    """The paper on the beta sweep (``hierarchical_4d``, overtaking): beta = 1 overtakes, beta < 0.3
    stays behind; no statement in between (None)."""
    if beta < 0.3:
        return Expectation("stays behind (beta < 0.3)", ("stayed_behind",), _STAYS_BEHIND)
    if abs(beta - 1.0) < 1e-12:
        return Expectation("overtakes (beta = 1)", _PASSED, ("changes_lane", "ends_ahead", "no_collision"))
    return None


#: Outcome kinds that end ahead of her in her lane (the beta sweep's summary, :func:`switch_beta`).
_AHEAD = ("overtook_merged_back", "ahead_in_lane")


@dataclass(frozen=True)
class BetaSwitch:
    """Where a beta sweep's behaviour changes (betas in the sweep's units, None: no such beta).

    ``last_behind``: the largest beta below ``first_not_behind`` (all of which stay behind);
    ``first_not_behind``: the smallest beta that does not stay behind; ``first_overtake``: the
    smallest beta that overtakes or ends ahead in her lane; ``monotone``: every beta above
    ``first_not_behind`` also does not stay behind."""

    last_behind: float | None
    first_not_behind: float | None
    first_overtake: float | None
    monotone: bool


def switch_beta(results: list[tuple[float, Outcome]]) -> BetaSwitch:
    """Summarise a beta sweep; ``results``: ``(beta, outcome)`` pairs in any order."""
    pts = sorted(results, key=lambda p: p[0])
    not_behind = [b for b, o in pts if o.kind != "stayed_behind"]
    over = [b for b, o in pts if o.kind in _AHEAD]
    first = min(not_behind) if not_behind else None
    below = [b for b, _ in pts if first is not None and b < first]
    last = max(below) if below else (pts[-1][0] if (pts and first is None) else None)
    monotone = first is None or all(o.kind != "stayed_behind" for b, o in pts if b >= first)
    return BetaSwitch(last, first, min(over) if over else None, monotone)


_TL_INITS = ("the `paper_long` preset starts the M = 20 solve from three initialisations (full left, straight, "
             "full right steering) and keeps the best; from the full-right start our projected L-BFGS finds the "
             "lane change that the paper's long-horizon baseline missed. See the diagnostics table: with the single "
             "`shifted` initialisation (warm start only) `tactical_long` behaves as the paper says. Planner "
             "settings, not scenario numbers; reported to the tactical owner, not tuned here.")
#: Likely causes of disagreements, printed beside a ✘ (only when the outcome does disagree); keyed
#: by the case key or its first three parts (study/scenario/ego).
NOTES: dict[str, str] = {
    "matrix/easy_merge/tactical": (
        "with M = 5 (0.5 s) and only the `shifted` warm start from straight driving, the left lane's Gaussian "
        "lane reward (sigma = 0.25 lane widths, as the authors' `gaussian(width=0.5)`) has a gradient of "
        "~exp(-8) at the ego's position 3.7 m away, so the optimiser never leaves the right lane (a flat local "
        "optimum, not a decision). The diagnostics table shows it merges within about 1 s once it is given "
        "full-left/right initialisations or a twice-wider lane reward. The authors' implementation presumably "
        "had more lateral reach in its initialisation or reward; the shipped presets do not."),
    "matrix/hard_merge/tactical_long": _TL_INITS,
    "matrix/overtaking/tactical_long": _TL_INITS,
    "slow_human/overtaking_slow_human/tactical_long": _TL_INITS,
    "matrix/overtaking/hierarchical_4d": (
        "the 4D AV closes in behind (its Boltzmann model of the human gives her moving over some probability) "
        "and then, against the `optimizer` human who does not yield, keeps waiting instead of switching to the "
        "pass within 15 s. This outcome is a coin flip: moving the start by 1 cm or 1 cm/s flips it both ways "
        "(6 of 16 such starts overtake; hierarchical_3d passes in all), and commit 5a5e3ff, which changed "
        "the tactical objective only by rounding (relative 1e-14, checked), flipped the nominal start from "
        "overtaking (out 3.8 s, back 6.7 s) to waiting: the solver picks a different local optimum at "
        "t = 3.0 s. In the beta sweep neighbouring betas take her lane or overtake while beta = 1 waits. The 4D grid is "
        "coarse (12 lateral cells, v_rel within +-11 m/s), so small changes in the tactical optimum flip the "
        "terminal-value ranking of waiting vs passing. Reported to the strategic/tactical owners."),
    "beta/overtaking/hierarchical_4d": (
        "see the 4D overtaking row: at beta = 1 the 4D AV waits behind for a yield the optimizer human never "
        "gives; the sweep is not monotone in beta (see its summary line), which points at the fragile "
        "wait-vs-pass ranking rather than at the rationality model itself."),
    "influence/hard_merge/hierarchical_3d": (
        "with the influence term ours still waits until it has passed before moving over, but then cuts in "
        "much closer (see its min gap) -- the paper's aggressive behaviour shows up as a near miss rather "
        "than an early merge attempt. Our influence term uses the exact response Jacobian of the human's "
        "best response at the IBR solution; the authors' (Theano, nested) form may weight it differently."),
    "influence/hard_merge/hierarchical_4d": (
        "see the 3D influence row; with influence the 4D AV moves over while still behind and the human "
        "moves to the right lane to let it in."),
}
