<?xml version="1.0" encoding="UTF-8"?>
<!-- The entry's lane runs on as n2_0 (an added lane); n2_2, the left lane, has no successor;
     at s the right lane leads both to the exit and on (to n4_1: n4_0 is the bus lane). -->
<connections>
    <connection from="n1" to="n2" fromLane="0" toLane="1"/>
    <connection from="n1" to="n2" fromLane="1" toLane="2"/>
    <connection from="onramp" to="n2" fromLane="0" toLane="0"/>
    <connection from="n2" to="n3" fromLane="0" toLane="0"/>
    <connection from="n2" to="n3" fromLane="1" toLane="1"/>
    <connection from="n3" to="offramp" fromLane="0" toLane="0"/>
    <connection from="n3" to="n4" fromLane="0" toLane="1"/>
    <connection from="n3" to="n4" fromLane="1" toLane="2"/>
</connections>
