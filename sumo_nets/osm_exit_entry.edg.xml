<?xml version="1.0" encoding="UTF-8"?>
<!-- No lane width: netconvert's (and OSM imports') default 3.2 m. Motorway 33.33 m/s (120 km/h),
     ramps 22.22 m/s. The ramps' edge lines start (end) on the motorway's right border. -->
<edges>
    <edge id="m1" from="a" to="b" numLanes="3" speed="33.33"/>
    <edge id="m2" from="b" to="c" numLanes="2" speed="33.33"/>
    <edge id="m3" from="c" to="d" numLanes="3" speed="33.33"/>
    <edge id="m4" from="d" to="e" numLanes="2" speed="33.33"/>
    <edge id="exit" from="b" to="x" numLanes="1" speed="22.22" shape="700.0,-6.4 800.0,-16.0 900.0,-60.0 1000.0,-150.0"/>
    <edge id="entry" from="y" to="c" numLanes="1" speed="22.22" shape="850.0,-150.0 950.0,-60.0 1100.0,-14.0 1200.0,-6.4"/>
</edges>
