<?xml version="1.0" encoding="UTF-8"?>
<!-- The exit takes the right lane only; the through lanes shift index at b and back at c; the
     entry feeds the acceleration lane m3_0, which has no successor (it ends at d). -->
<connections>
    <connection from="m1" to="exit" fromLane="0" toLane="0"/>
    <connection from="m1" to="m2" fromLane="1" toLane="0"/>
    <connection from="m1" to="m2" fromLane="2" toLane="1"/>
    <connection from="m2" to="m3" fromLane="0" toLane="1"/>
    <connection from="m2" to="m3" fromLane="1" toLane="2"/>
    <connection from="entry" to="m3" fromLane="0" toLane="0"/>
    <connection from="m3" to="m4" fromLane="1" toLane="0"/>
    <connection from="m3" to="m4" fromLane="2" toLane="1"/>
</connections>
