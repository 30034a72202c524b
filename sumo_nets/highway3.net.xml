<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-14T21:54:01.523244+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="highway3.nod.xml"/>
        <edge-files value="highway3.edg.xml"/>
    </input>

    <output>
        <output-file value="highway3.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,2000.00,0.00" origBoundary="0.00,0.00,2000.00,0.00" projParameter="!"/>

    <edge id=":mid_0" function="internal">
        <lane id=":mid_0_0" index="0" speed="50.00" length="0.10" width="3.70" shape="1000.00,-3.70 1000.00,-3.70"/>
        <lane id=":mid_0_1" index="1" speed="50.00" length="0.10" width="3.70" shape="1000.00,0.00 1000.00,0.00"/>
        <lane id=":mid_0_2" index="2" speed="50.00" length="0.10" width="3.70" shape="1000.00,3.70 1000.00,3.70"/>
    </edge>

    <edge id="h3a" from="start" to="mid" priority="-1" spreadType="center">
        <lane id="h3a_0" index="0" speed="50.00" length="1000.00" width="3.70" shape="0.00,-3.70 1000.00,-3.70"/>
        <lane id="h3a_1" index="1" speed="50.00" length="1000.00" width="3.70" shape="0.00,0.00 1000.00,0.00"/>
        <lane id="h3a_2" index="2" speed="50.00" length="1000.00" width="3.70" shape="0.00,3.70 1000.00,3.70"/>
    </edge>
    <edge id="h3b" from="mid" to="end" priority="-1" spreadType="center">
        <lane id="h3b_0" index="0" speed="50.00" length="1000.00" width="3.70" shape="1000.00,-3.70 2000.00,-3.70"/>
        <lane id="h3b_1" index="1" speed="50.00" length="1000.00" width="3.70" shape="1000.00,0.00 2000.00,0.00"/>
        <lane id="h3b_2" index="2" speed="50.00" length="1000.00" width="3.70" shape="1000.00,3.70 2000.00,3.70"/>
    </edge>

    <junction id="end" type="dead_end" x="2000.00" y="0.00" incLanes="h3b_0 h3b_1 h3b_2" intLanes="" shape="2000.00,-5.55 2000.00,5.55"/>
    <junction id="mid" type="priority" x="1000.00" y="0.00" incLanes="h3a_0 h3a_1 h3a_2" intLanes=":mid_0_0 :mid_0_1 :mid_0_2" shape="1000.00,5.55 1000.00,-5.55 1000.00,5.55">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="start" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,5.55 0.00,-5.55"/>

    <connection from="h3a" to="h3b" fromLane="0" toLane="0" via=":mid_0_0" dir="s" state="M"/>
    <connection from="h3a" to="h3b" fromLane="1" toLane="1" via=":mid_0_1" dir="s" state="M"/>
    <connection from="h3a" to="h3b" fromLane="2" toLane="2" via=":mid_0_2" dir="s" state="M"/>

    <connection from=":mid_0" to="h3b" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":mid_0" to="h3b" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":mid_0" to="h3b" fromLane="2" toLane="2" dir="s" state="M"/>

</net>
