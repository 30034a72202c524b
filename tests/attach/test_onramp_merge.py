"""An entry from an on-ramp into dense motorway traffic: SUMO's own ramp example (eclipse-sumo
wheel, ``tools/game/ramp.sumocfg``, its own demand and 0.2 s step), the on-ramp vehicle
``onramp.5`` taken over with default settings and compared with SUMO's own driver for it
(``--compare``). Over the 110 m of its acceleration lane the frame of its route passes from the
centre of that lane to the centre of the lane it continues in, so the parallel lanes there run
askew to the frame; the envelope reads each car's heading relative to its own lane, so the cars
passing beside the ego are no cut-ins it must brake for, SUMO's driver merges it once its lane
change is handed over, and it is taken back in the lane that continues. Its trip takes no longer
than 1.10 times SUMO's driver's, with no collision (real libsumo; the configuration's end cut to
just after its arrival)."""

from __future__ import annotations

import json

from ramp_takeover import attach_on_ramp

#: onramp.5 departs at 15.6 s; SUMO's own driver arrives at 103.8 s.
END_S = 112.0


def test_an_entry_into_dense_traffic_merges_and_drives_its_trip_as_fast_as_sumos_driver(tmp_path):
    run = attach_on_ramp(tmp_path, "onramp.5", END_S, "--compare")
    folder, trip, log = run.folder, run.trip, run.log
    compare = json.loads((folder / "compare.json").read_text())
    assert trip["success"] and trip["reached_handback"], trip
    assert not trip.get("collision", False) and "collision" not in trip["reason"], trip
    ratio = compare["trip_time_ratio"]
    assert ratio <= 1.10, (ratio, trip)
    events = log.events
    merges = [e for e in events if e.kind.startswith("merge_")]
    # handed over once and taken back in the lane that continues, not by an emergency brake
    assert [e.kind for e in merges] == ["merge_handover", "merge_takeback"], merges
    assert "continues along the route" in merges[1].detail, merges
