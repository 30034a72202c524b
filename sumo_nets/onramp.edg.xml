<?xml version="1.0" encoding="UTF-8"?>
<!-- 3.7 m lanes spread to the right of the edge line, so the through lanes line up across edges;
     "merge" has the acceleration lane as its lane 0, which has no successor (the lane ends). -->
<edges>
    <edge id="in" from="a" to="b" numLanes="2" speed="50.0" width="3.7"/>
    <edge id="merge" from="b" to="c" numLanes="3" speed="50.0" width="3.7"/>
    <edge id="out" from="c" to="d" numLanes="2" speed="50.0" width="3.7"/>
    <edge id="ramp" from="r" to="b" numLanes="1" speed="30.0" width="3.7" shape="300.0,-60.0 450.0,-30.0 560.0,-11.1 600.0,-7.4"/>
</edges>
