"""The ``outputs:`` section of a scenario (and of ``attach``): what a run folder holds.

Our own files are always written (``config.resolved.yaml``, ``trajectory.csv``, ``metrics.json``,
``episode.npz``); ``plot`` adds the pictures, ``fcd`` SUMO's floating-car data. The three SUMO
outputs ask SUMO itself to write, into the run folder:

- ``tripinfo`` -> ``tripinfo.xml`` (``--tripinfo-output``, unfinished trips included: an
  externally driven ego never arrives): per vehicle depart/arrival, route length, time loss,
  depart delay.
- ``statistics`` -> ``statistics.xml`` (``--statistic-output``): SUMO's run totals, among them its
  safety counts (collisions, emergency stops, emergency braking) and teleports.
- ``ssm`` -> ``ssm.xml``: SUMO's SSM device on the ego only (``--device.ssm.explicit <ego>``),
  measures TTC, DRAC and PET, a conflict recorded while any measure is past its threshold
  (``ssm_ttc_s``, ``ssm_drac_mps2``, ``ssm_pet_s``) for a foe within ``ssm_range_m``.

``metrics.json`` then carries SUMO's figures under ``sumo`` beside ours
(:mod:`hgtp_sumo.metrics.sumo_outputs`). Pure schema, no SUMO.
"""

from __future__ import annotations

from pydantic import Field

from .base import Strict


class OutputsConfig(Strict):
    """Which files a run writes besides the always-written ones (see the module docstring)."""

    plot: bool = True
    fcd: bool = False
    tripinfo: bool = False
    statistics: bool = False
    ssm: bool = False
    #: SSM device: foes farther than this are not checked [m] (SUMO's default is 50 m).
    ssm_range_m: float = Field(default=50.0, gt=0.0, le=1000.0)
    #: SSM conflict thresholds: TTC below [s], DRAC above [m/s^2], PET below [s] (SUMO's defaults).
    ssm_ttc_s: float = Field(default=3.0, gt=0.0, le=100.0)
    ssm_drac_mps2: float = Field(default=3.0, gt=0.0, le=100.0)
    ssm_pet_s: float = Field(default=2.0, gt=0.0, le=100.0)

    @property
    def any_sumo(self) -> bool:
        """True when SUMO writes at least one of its own outputs."""
        return self.tripinfo or self.statistics or self.ssm
