"""SUMO's own outputs of a run (tripinfo, statistic output, SSM device) read back, and set beside
our metrics.

SUMO measures safety its own way, and the two views differ on purpose (README "SUMO's own
outputs"): SUMO counts a collision only when a vehicle's *lane position* overlaps its leader on
the same lane (an externally moved car that swings partly into the next lane is not seen), and
its SSM device computes TTC/DRAC/PET from the lane-based leader/follower relations and crossing
points, not from oriented rectangles. Ours (:mod:`hgtp_sumo.metrics.episode`) are geometric.

Definitions used here (SUMO 1.28's file formats):

- ``statistics.xml``: ``<safety collisions emergencyStops emergencyBraking>``, ``<teleports
  total>``, ``<vehicles loaded inserted running waiting>``, ``<vehicleTripStatistics ...>``.
- ``tripinfo.xml``: one ``<tripinfo>`` per vehicle; ``arrival="-1"`` for unfinished trips.
- ``ssm.xml``: one ``<conflict ego foe begin end>`` per conflict episode, with its ``minTTC``,
  ``maxDRAC`` and ``PET`` children (``value="NA"`` when that measure never crossed its threshold).

Pure functions of files, no SUMO. Results are dataclasses (:class:`SumoSummary`); their JSON form
(the ``sumo`` section of ``metrics.json``) is written and read in :mod:`hgtp_sumo.runner.run_folder`.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping


class SumoOutputError(ValueError):
    """A SUMO output file is missing or not the XML SUMO writes."""


def _num(value: str | None) -> float:
    if value is None or value in ("NA", ""):
        return math.nan
    try:
        return float(value)
    except ValueError:
        return math.nan


def _root(path: Path, tag: str) -> ET.Element:
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise SumoOutputError(f"{path}: cannot read SUMO output ({exc})") from None
    if root.tag != tag:
        raise SumoOutputError(f"{path}: expected <{tag}>, got <{root.tag}>")
    return root


@dataclass(frozen=True, slots=True)
class Trip:
    """One vehicle's ``<tripinfo>``; times [s], lengths [m]; ``arrival_s`` NaN if unfinished."""

    vehicle_id: str
    vtype: str
    depart_s: float
    arrival_s: float
    duration_s: float
    route_length_m: float
    time_loss_s: float
    depart_delay_s: float
    waiting_time_s: float

    @property
    def finished(self) -> bool:
        return math.isfinite(self.arrival_s) and self.arrival_s >= 0.0


@dataclass(frozen=True, slots=True)
class SumoStatistics:
    """SUMO's run totals (``--statistic-output``)."""

    collisions: int
    emergency_stops: int
    emergency_braking: int
    teleports: int
    loaded: int
    inserted: int
    waiting: int
    mean_time_loss_s: float
    mean_depart_delay_s: float
    total_depart_delay_s: float


@dataclass(frozen=True, slots=True)
class SsmConflict:
    """One SSM conflict of the ego with ``foe`` between ``begin_s`` and ``end_s``: the extreme
    values of the measures while it lasted (NaN: that measure never crossed its threshold)."""

    ego: str
    foe: str
    begin_s: float
    end_s: float
    min_ttc_s: float
    min_ttc_time_s: float
    max_drac_mps2: float
    pet_s: float


def read_tripinfo(path: str | Path) -> tuple[Trip, ...]:
    """Every ``<tripinfo>`` of ``path`` (``--tripinfo-output``)."""
    root = _root(Path(path), "tripinfos")
    out = []
    for e in root.iter("tripinfo"):
        arrival = _num(e.get("arrival"))
        out.append(Trip(
            vehicle_id=e.get("id", ""), vtype=e.get("vType", ""), depart_s=_num(e.get("depart")),
            arrival_s=arrival if arrival >= 0.0 else math.nan, duration_s=_num(e.get("duration")),
            route_length_m=_num(e.get("routeLength")), time_loss_s=_num(e.get("timeLoss")),
            depart_delay_s=_num(e.get("departDelay")), waiting_time_s=_num(e.get("waitingTime")),
        ))
    return tuple(out)


def read_statistics(path: str | Path) -> SumoStatistics:
    """SUMO's totals from ``path`` (``--statistic-output``)."""
    root = _root(Path(path), "statistics")

    def get(tag: str) -> Mapping[str, str]:
        e = root.find(tag)
        return e.attrib if e is not None else {}

    safety, tele, veh, trips = get("safety"), get("teleports"), get("vehicles"), get("vehicleTripStatistics")
    return SumoStatistics(
        collisions=int(_num(safety.get("collisions")) or 0),
        emergency_stops=int(_num(safety.get("emergencyStops")) or 0),
        emergency_braking=int(_num(safety.get("emergencyBraking")) or 0),
        teleports=int(_num(tele.get("total")) or 0),
        loaded=int(_num(veh.get("loaded")) or 0),
        inserted=int(_num(veh.get("inserted")) or 0),
        waiting=int(_num(veh.get("waiting")) or 0),
        mean_time_loss_s=_num(trips.get("timeLoss")),
        mean_depart_delay_s=_num(trips.get("departDelay")),
        total_depart_delay_s=_num(trips.get("totalDepartDelay")),
    )


def read_ssm(path: str | Path) -> tuple[SsmConflict, ...]:
    """Every ``<conflict>`` of ``path`` (the SSM device's file)."""
    root = _root(Path(path), "SSMLog")
    out = []
    for c in root.iter("conflict"):
        ttc = c.find("minTTC")
        drac = c.find("maxDRAC")
        pet = c.find("PET")
        out.append(SsmConflict(
            ego=c.get("ego", ""), foe=c.get("foe", ""), begin_s=_num(c.get("begin")), end_s=_num(c.get("end")),
            min_ttc_s=_num(ttc.get("value")) if ttc is not None else math.nan,
            min_ttc_time_s=_num(ttc.get("time")) if ttc is not None else math.nan,
            max_drac_mps2=_num(drac.get("value")) if drac is not None else math.nan,
            pet_s=_num(pet.get("value")) if pet is not None else math.nan,
        ))
    return tuple(out)


def _nanmin(xs) -> float:
    xs = [x for x in xs if math.isfinite(x)]
    return min(xs) if xs else math.nan


def _nanmax(xs) -> float:
    xs = [x for x in xs if math.isfinite(x)]
    return max(xs) if xs else math.nan


@dataclass(frozen=True, slots=True)
class TripTotals:
    """Totals of SUMO's trips (``tripinfo.xml``): how many, finished, depart delays [s]."""

    count: int
    finished: int
    total_depart_delay_s: float
    max_depart_delay_s: float


@dataclass(frozen=True, slots=True)
class EgoTrip:
    """The ego's own ``<tripinfo>`` (times [s], length [m]; NaN where SUMO has none)."""

    depart_s: float
    arrival_s: float
    duration_s: float
    route_length_m: float
    time_loss_s: float
    depart_delay_s: float


@dataclass(frozen=True, slots=True)
class SsmSummary:
    """The ego's SSM conflicts: count, foes, the smallest TTC (with its foe and time), the largest
    DRAC [m/s^2] and the smallest PET [s] (NaN / None: never crossed its threshold)."""

    conflicts: int
    foes: tuple[str, ...]
    min_ttc_s: float
    min_ttc_foe: str | None
    min_ttc_time_s: float
    max_drac_mps2: float
    min_pet_s: float


@dataclass(frozen=True, slots=True)
class OursBesideSumo:
    """Our safety figures beside SUMO's (:func:`safety_side_by_side`): ``(ours, sumo)`` per
    quantity (``sumo`` None when its file was not asked for) and the quantities that differ."""

    ego_collision: tuple[bool, bool]
    collisions: tuple[int, int | None]
    ego_min_ttc_s: tuple[float | None, float | None]
    differ: tuple[str, ...]


@dataclass(frozen=True)
class SumoSummary:
    """SUMO's figures of a run (:func:`sumo_summary`): the output files asked for (``files``),
    those SUMO did not write (``missing``), and from those it did: ``statistics``, ``trips``
    with the ``ego_trip`` (None when the ego has no trip in the file), ``ssm``; ``vs_ours`` our
    figures beside them. In ``metrics.json`` under ``sumo`` (:mod:`hgtp_sumo.runner.run_folder`)."""

    files: tuple[str, ...]
    missing: tuple[str, ...]
    statistics: SumoStatistics | None = None
    trips: TripTotals | None = None
    ego_trip: EgoTrip | None = None
    ssm: SsmSummary | None = None
    vs_ours: OursBesideSumo | None = None


def sumo_summary(files: Mapping[str, Path], ego_id: str) -> SumoSummary:
    """SUMO's figures from the outputs present in ``files`` (``{"tripinfo"|"statistics"|"ssm":
    path}``): ``statistics`` (its safety counts and totals), ``ego_trip`` and trip totals,
    ``ssm`` (the ego's conflicts: count, min TTC, max DRAC, min PET). A file SUMO did not write
    (e.g. the run failed before SUMO started) is listed under ``missing``."""
    missing: list[str] = []
    parts: dict[str, Any] = {}
    for kind, path in sorted(files.items()):
        if not Path(path).is_file():
            missing.append(Path(path).name)
            continue
        if kind == "statistics":
            parts["statistics"] = read_statistics(path)
        elif kind == "tripinfo":
            trips = read_tripinfo(path)
            ego = next((t for t in trips if t.vehicle_id == ego_id), None)
            parts["trips"] = TripTotals(
                len(trips), sum(t.finished for t in trips),
                sum(t.depart_delay_s for t in trips if math.isfinite(t.depart_delay_s)),
                _nanmax(t.depart_delay_s for t in trips))
            parts["ego_trip"] = None if ego is None else EgoTrip(
                ego.depart_s, ego.arrival_s, ego.duration_s, ego.route_length_m, ego.time_loss_s, ego.depart_delay_s)
        elif kind == "ssm":
            conflicts = [c for c in read_ssm(path) if c.ego == ego_id]
            ttc = [c for c in conflicts if math.isfinite(c.min_ttc_s)]
            worst = min(ttc, key=lambda c: c.min_ttc_s) if ttc else None
            parts["ssm"] = SsmSummary(
                len(conflicts), tuple(sorted({c.foe for c in conflicts})),
                worst.min_ttc_s if worst else math.nan, worst.foe if worst else None,
                worst.min_ttc_time_s if worst else math.nan,
                _nanmax(c.max_drac_mps2 for c in conflicts), _nanmin(c.pet_s for c in conflicts))
    return SumoSummary(files=tuple(sorted(p.name for p in files.values())), missing=tuple(missing), **parts)


def safety_side_by_side(ours, sumo: SumoSummary, ego_id: str, ttc_threshold_s: float = 3.0) -> OursBesideSumo:
    """Our safety figures (``ours``: the run's :class:`~hgtp_sumo.metrics.episode.EpisodeMetrics`)
    beside SUMO's (``sumo``), one ``(ours, sumo)`` pair per quantity (``sumo`` None when SUMO's
    file was not asked for), and ``differ``: the quantities on which they disagree.

    - ``ego_collision``: ours (oriented rectangles) vs SUMO's collision list entries with the ego.
    - ``collisions``: our collision count vs ``statistics.collisions`` (all vehicles).
    - ``ego_min_ttc_s``: our smallest ego-human TTC vs the SSM device's smallest TTC of the ego;
      SUMO records a TTC only below its threshold ``ttc_threshold_s``, so ours is compared only
      when it is below that too; they "differ" when one is defined and the other not, or by more
      than 0.15 s (one step plus SUMO's rounding of the file to 0.01 s).
    """
    our_ttc = [h.min_ttc_s for h in ours.ego_humans if math.isfinite(h.min_ttc_s)]
    our_min_ttc = min(our_ttc) if our_ttc else None
    our_below = our_min_ttc if our_min_ttc is not None and our_min_ttc < ttc_threshold_s else None
    our_ego_coll = any(ego_id in c.vehicles for c in ours.collisions)
    sumo_ego_coll = any(ego_id in (c.collider, c.victim) for c in ours.sumo_collisions)
    st, ssm = sumo.statistics, sumo.ssm
    ssm_ttc = None if ssm is None or not math.isfinite(ssm.min_ttc_s) else ssm.min_ttc_s
    differ = []
    if our_ego_coll != sumo_ego_coll:
        differ.append("ego_collision")
    if st is not None and len(ours.collisions) != st.collisions:
        differ.append("collisions")
    if ssm is not None and ((our_below is None) != (ssm_ttc is None)
                            or (ssm_ttc is not None and abs(our_below - ssm_ttc) > 0.15)):
        differ.append("ego_min_ttc_s")
    return OursBesideSumo((our_ego_coll, sumo_ego_coll), (len(ours.collisions), st.collisions if st else None),
                          (our_min_ttc, ssm_ttc), tuple(differ))
