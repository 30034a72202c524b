"""What ``--gui`` draws in sumo-gui: the ego tracked, its plan and its prediction of the human as
polygons updated every step, the partner car coloured.

:func:`plan_outline` is pure geometry (road frame -> SUMO x-y through the road's ``to_xy``): a
band of ``width_m`` around the planned centre line, as a closed polygon SUMO can draw.
:class:`GuiOverlay` sends it over the backend's API: ``polygon.add`` once, ``polygon.setShape``
every step, ``vehicle.setColor`` for the partner (restored when the partner changes). The view
calls (``gui.trackVehicle``, ``gui.setZoom``) are made only when the SUMO behind the API has a gui
(``hasGUI``); the polygons and colours work headless too, which is how they are tested. The
window itself cannot be tested headless.
"""

from __future__ import annotations

import numpy as np

from ..road import Road
from ..types import Command

PLAN_ID = "hgtp_ego_plan"
PREDICTION_ID = "hgtp_human_prediction"
#: RGBA colours: the ego's plan (green), the prediction of the human (orange), the partner car.
PLAN_RGBA = (0, 200, 0, 120)
PREDICTION_RGBA = (255, 140, 0, 120)
PARTNER_RGBA = (255, 215, 0, 255)
_LAYER = 50
_VIEW = "View #0"


def plan_outline(road: Road, states: np.ndarray, width_m: float) -> list[tuple[float, float]]:
    """Closed polygon (SUMO x-y [m]) of a band ``width_m`` wide around the planned positions
    ``states`` (T+1, >=2) ``[s, d, ...]``: left edge forward, right edge back."""
    st = np.asarray(states, dtype=float)
    s, d = st[:, 0], st[:, 1]
    if s.shape[0] == 1 or np.ptp(s) < 0.05:  # standing still: a small square
        s = np.array([s[0] - 0.5 * width_m, s[0] + 0.5 * width_m])
        d = np.array([d[0], d[0]])
    half = 0.5 * width_m
    lx, ly = road.to_xy(s, d + half)
    rx, ry = road.to_xy(s[::-1], d[::-1] - half)
    pts = list(zip(np.concatenate([lx, rx]).tolist(), np.concatenate([ly, ry]).tolist()))
    return pts + [pts[0]]


class GuiOverlay:
    """Draws the ego's plan and prediction into the simulation behind ``api``."""

    def __init__(self, api, road: Road, ego_id: str, *, track: bool = True):
        self.api = api
        self.road = road
        self.ego_id = ego_id
        self._added: set[str] = set()
        self._partner: str | None = None
        self._partner_colour = None
        has_gui = getattr(api, "hasGUI", None)
        self.has_gui = bool(has_gui()) if callable(has_gui) else False
        if track and self.has_gui:
            api.gui.trackVehicle(_VIEW, ego_id)
            api.gui.setZoom(_VIEW, 800.0)

    def _draw(self, pid: str, shape, rgba) -> None:
        if pid in self._added:
            self.api.polygon.setShape(pid, shape)
        else:
            self.api.polygon.add(pid, shape, rgba, fill=True, layer=_LAYER)
            self._added.add(pid)

    def update(self, cmd: Command, width_m: float) -> None:
        """Redraw for the ego's command of this step (its plan and its predictions)."""
        if cmd.plan is not None and cmd.plan.states.shape[0] >= 1:
            self._draw(PLAN_ID, plan_outline(self.road, cmd.plan.states, width_m), PLAN_RGBA)
        partner = (cmd.replan.partner or None) if cmd.replan is not None else None
        if partner is None or partner not in cmd.predictions:
            partner = next(iter(cmd.predictions), None) if cmd.predictions else None
        if partner is not None:
            pred = cmd.predictions[partner]
            self._draw(PREDICTION_ID, plan_outline(self.road, pred.states, width_m), PREDICTION_RGBA)
        if partner != self._partner:
            v = self.api.vehicle
            if self._partner is not None and self._partner_colour is not None:
                try:
                    v.setColor(self._partner, self._partner_colour)
                except Exception:  # the old partner may have left the simulation
                    pass
            if partner is not None:
                self._partner_colour = v.getColor(partner)
                v.setColor(partner, PARTNER_RGBA)
            self._partner = partner
