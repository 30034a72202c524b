"""Roads read from SUMO nets and the road frame (docs/design.md, 'Rooms' and 'Road frame').

- :mod:`.model`: :class:`Road` -- a straight single edge (exact affine frame) or a route
- :mod:`.frame`: :class:`ReferenceLine`, the curvilinear frame along a route (numba kernels)
- :mod:`.lanes`: :class:`LaneTable` / :class:`LaneSet`, the lanes present at each ``s``
- :mod:`.net`: :func:`load_road`, reading and validating nets and routes with sumolib
- :mod:`.continuation`: :class:`RouteLanes`, which lanes continue along a vehicle's own route
  and how far (SUMO's best lanes), and where each lane of the frame stops continuing
"""

from .continuation import RouteLanes, route_lanes
from .frame import ReferenceLine, build_reference_line
from .lanes import LaneGrid, LaneSet, LaneTable, lane_rule
from .model import Road
from .net import NetError, VehicleRoute, load_road, load_vehicle_route, with_approaches

__all__ = ["LaneGrid", "LaneSet", "LaneTable", "NetError", "ReferenceLine", "Road", "RouteLanes", "build_reference_line",
           "VehicleRoute", "lane_rule", "load_road", "load_vehicle_route", "route_lanes", "with_approaches"]
