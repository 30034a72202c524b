"""Agreement of two episodes of the same start: outcome descriptors, trivial baseline, trajectories.

- :func:`agreement`: two :class:`~hgtp_sumo.metrics.descriptors.OutcomeDescriptor` agree when
  both cars have the same lane sequence, the final order is the same (``alongside`` is its own
  value), the yield is the same, both collide or neither does, and every lane change (of either
  car) is within :data:`CHANGE_TIME_TOL_S` of its counterpart. The result names every part that
  differs (:class:`Agreement`).
- :func:`trivial_baseline`: the score of guessing, for every run, its group's (scenario's) most
  common outcome among the reference runs -- what a measure of agreement must beat to mean
  anything. The guess is a descriptor itself: the most common :func:`outcome_key` of the group,
  with the median change times of the group's runs of that key, judged by :func:`agreement`.
- :func:`trajectory_agreement`: the RMS distance between two trajectories of one car over their
  common time steps and the first time they part by more than :data:`PART_M`.

Pure functions; no SUMO.
"""

from __future__ import annotations

import math
import statistics
from collections import Counter
from dataclasses import dataclass
from typing import Hashable, Iterable

import numpy as np

from ..metrics.descriptors import OutcomeDescriptor

#: Two lane changes are "the same" when their times differ by at most this [s].
CHANGE_TIME_TOL_S = 1.0
#: Two trajectories of a car "part" when their positions are further apart than this [m].
PART_M = 1.0


@dataclass(frozen=True)
class Agreement:
    """``agrees``: every descriptor matches; ``differences``: what does not, in plain words
    (reference first, then the compared run), empty when it agrees."""

    agrees: bool
    differences: tuple[str, ...]


def _seq(lanes: tuple[int, ...]) -> str:
    return "→".join(str(x) for x in lanes)


def agreement(reference: OutcomeDescriptor, other: OutcomeDescriptor,
              time_tol_s: float = CHANGE_TIME_TOL_S) -> Agreement:
    """Compare ``other`` with ``reference`` (module docstring); ``time_tol_s`` [s]."""
    diff: list[str] = []
    for who, her in (("ego", "AV"), ("human", "her")):
        la, lb = getattr(reference, f"{who}_lanes"), getattr(other, f"{who}_lanes")
        if la != lb:
            diff.append(f"{her} lanes {_seq(la)} vs {_seq(lb)}")
            continue
        ta, tb = getattr(reference, f"{who}_change_times_s"), getattr(other, f"{who}_change_times_s")
        for k, (a, b) in enumerate(zip(ta, tb)):
            if abs(a - b) > time_tol_s + 1e-9:
                diff.append(f"{her} change {k + 1} at {a:.1f} vs {b:.1f} s")
    if reference.final_order != other.final_order:
        diff.append(f"ends {reference.final_order} ({reference.final_rel_s_m:+.1f} m) vs {other.final_order} "
                    f"({other.final_rel_s_m:+.1f} m)")
    if reference.human_yielded != other.human_yielded:
        word = lambda d: "yielded" if d.human_yielded else "kept her lane"  # noqa: E731
        diff.append(f"she {word(reference)} ({reference.human_yield_m:.1f} m) vs {word(other)} ({other.human_yield_m:.1f} m)")
    if reference.collision != other.collision:
        diff.append(f"collision {'yes' if reference.collision else 'no'} vs {'yes' if other.collision else 'no'}")
    return Agreement(not diff, tuple(diff))


def outcome_key(d: OutcomeDescriptor) -> tuple:
    """What two descriptors must share to agree, timing aside: both lane sequences, the final
    order, the yield and the collision."""
    return (d.ego_lanes, d.human_lanes, d.final_order, d.human_yielded, d.collision)


@dataclass(frozen=True)
class Baseline:
    """The trivial baseline: ``guesses`` per group (its most common outcome as a descriptor, how
    many of the group's reference runs have its key, and how many reference runs the group has),
    ``hits`` of ``total`` scored runs agreeing with their group's guess under :func:`agreement`,
    and ``hit`` per scored run (in the order given)."""

    guesses: dict[Hashable, tuple[OutcomeDescriptor, int, int]]
    hits: int
    total: int
    hit: tuple[bool, ...]


def _median_or_nan(xs: list[float]) -> float:
    return float(statistics.median(xs)) if xs else math.nan


def trivial_baseline(runs: Iterable[tuple[Hashable, OutcomeDescriptor]],
                     evaluate: Iterable[tuple[Hashable, OutcomeDescriptor]] | None = None,
                     time_tol_s: float = CHANGE_TIME_TOL_S) -> Baseline:
    """Score the guess "every run of a group ends as the group's most common outcome".
    ``runs``: ``(group, descriptor)`` of every reference run, from which the guesses are made;
    ``evaluate``: the runs scored (default: ``runs`` themselves; each group must have a guess).
    The guess of a group is its most common :func:`outcome_key` (ties: the key seen first) with
    the median change times and final gap of the group's runs of that key; a run counts as a hit
    when :func:`agreement` (``time_tol_s``) says its descriptor agrees with the guess."""
    items = list(runs)
    scored = items if evaluate is None else list(evaluate)
    groups: dict[Hashable, list[OutcomeDescriptor]] = {}
    for g, d in items:
        groups.setdefault(g, []).append(d)
    guesses: dict[Hashable, tuple[OutcomeDescriptor, int, int]] = {}
    for g, ds in groups.items():
        counts = Counter(outcome_key(d) for d in ds)
        best = max(counts.values())
        key = next(outcome_key(d) for d in ds if counts[outcome_key(d)] == best)
        same = [d for d in ds if outcome_key(d) == key]
        first = same[0]

        def med(attr: str) -> tuple[float, ...]:
            n = len(getattr(first, attr))
            return tuple(_median_or_nan([getattr(d, attr)[k] for d in same]) for k in range(n))

        merge = [d.merge_time_s for d in same if d.merge_time_s is not None]
        guess = OutcomeDescriptor(
            ego_lanes=first.ego_lanes, ego_change_times_s=med("ego_change_times_s"), human_lanes=first.human_lanes,
            human_change_times_s=med("human_change_times_s"), final_order=first.final_order,
            final_rel_s_m=_median_or_nan([d.final_rel_s_m for d in same]), band_m=first.band_m,
            target_lane=first.target_lane, human_yield_m=_median_or_nan([d.human_yield_m for d in same]),
            human_yielded=first.human_yielded, merge_time_s=_median_or_nan(merge) if merge else None,
            collision=first.collision)
        guesses[g] = (guess, best, len(ds))
    missing = sorted({str(g) for g, _ in scored if g not in guesses})
    if missing:
        raise ValueError(f"no reference runs for group(s) {missing}")
    hit = tuple(agreement(d, guesses[g][0], time_tol_s).agrees for g, d in scored)
    return Baseline(guesses, sum(hit), len(scored), hit)


@dataclass(frozen=True)
class TrajectoryAgreement:
    """One car's two trajectories over their common steps: ``rms_m`` the RMS distance of the
    positions ``(s, d)`` [m] (NaN: no common step), ``parting_time_s`` the first common time [s]
    at which they are more than ``part_m`` apart (None: never), ``common_s`` the common duration
    [s] (first to last common step)."""

    rms_m: float
    parting_time_s: float | None
    common_s: float
    part_m: float = PART_M


def trajectory_agreement(t_a: np.ndarray, a: np.ndarray, t_b: np.ndarray, b: np.ndarray, dt_s: float = 0.1,
                         part_m: float = PART_M) -> TrajectoryAgreement:
    """Compare ``a`` (T_a, >=2) and ``b`` (T_b, >=2) ``[s, d, ...]`` [m] sampled at ``t_a``,
    ``t_b`` [s], matched on the ``dt_s`` grid (steps where either is NaN are left out)."""
    ia = {int(round(t / dt_s)): i for i, t in enumerate(np.asarray(t_a, dtype=float))}
    pairs = [(ia[k], j) for j, k in enumerate(int(round(t / dt_s)) for t in np.asarray(t_b, dtype=float)) if k in ia]
    if not pairs:
        return TrajectoryAgreement(math.nan, None, 0.0, part_m)
    i, j = map(np.asarray, zip(*pairs))
    diff = np.asarray(a, dtype=float)[i, :2] - np.asarray(b, dtype=float)[j, :2]
    ok = np.all(np.isfinite(diff), axis=1)
    if not ok.any():
        return TrajectoryAgreement(math.nan, None, 0.0, part_m)
    t = np.asarray(t_b, dtype=float)[j][ok]
    dist = np.hypot(diff[ok, 0], diff[ok, 1])
    apart = np.flatnonzero(dist > part_m)
    return TrajectoryAgreement(float(np.sqrt(np.mean(dist**2))), float(t[apart[0]]) if apart.size else None,
                               float(t[-1] - t[0]), part_m)
