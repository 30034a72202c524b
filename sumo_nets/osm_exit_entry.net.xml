<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-24T15:00:02.391326+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="osm_exit_entry.nod.xml"/>
        <edge-files value="osm_exit_entry.edg.xml"/>
        <connection-files value="osm_exit_entry.con.xml"/>
    </input>

    <output>
        <output-file value="osm_exit_entry.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="0.00,-150.00,2400.00,0.00" origBoundary="0.00,-150.00,2400.00,0.00" projParameter="!"/>

    <edge id=":b_0" function="internal">
        <lane id=":b_0_0" index="0" speed="27.77" length="3.15" shape="698.35,-8.00 699.28,-8.00 699.92,-8.02 700.56,-8.06 701.49,-8.15"/>
    </edge>
    <edge id=":b_1" function="internal">
        <lane id=":b_1_0" index="0" speed="33.33" length="3.15" shape="698.35,-4.80 701.50,-4.80"/>
        <lane id=":b_1_1" index="1" speed="33.33" length="3.15" shape="698.35,-1.60 701.50,-1.60"/>
    </edge>
    <edge id=":c_0" function="internal">
        <lane id=":c_0_0" index="0" speed="27.77" length="3.12" shape="1198.50,-8.12 1201.62,-8.00"/>
    </edge>
    <edge id=":c_1" function="internal">
        <lane id=":c_1_0" index="0" speed="33.33" length="3.12" shape="1198.50,-4.80 1201.62,-4.80"/>
        <lane id=":c_1_1" index="1" speed="33.33" length="3.12" shape="1198.50,-1.60 1201.62,-1.60"/>
    </edge>
    <edge id=":d_0" function="internal">
        <lane id=":d_0_0" index="0" speed="33.33" length="8.00" shape="1496.00,-4.80 1504.00,-4.80"/>
        <lane id=":d_0_1" index="1" speed="33.33" length="8.00" shape="1496.00,-1.60 1504.00,-1.60"/>
    </edge>

    <edge id="entry" from="y" to="c" priority="-1" shape="850.00,-150.00 950.00,-60.00 1100.00,-14.00 1200.00,-6.40">
        <lane id="entry_0" index="0" speed="22.22" length="389.03" shape="851.07,-151.19 950.81,-61.43 1100.30,-15.58 1198.50,-8.12"/>
    </edge>
    <edge id="exit" from="b" to="x" priority="-1" shape="700.00,-6.40 800.00,-16.00 900.00,-60.00 1000.00,-150.00">
        <lane id="exit_0" index="0" speed="22.22" length="341.57" shape="701.49,-8.15 799.59,-17.57 899.12,-61.36 998.93,-151.19"/>
    </edge>
    <edge id="m1" from="a" to="b" priority="-1">
        <lane id="m1_0" index="0" speed="33.33" length="698.35" shape="0.00,-8.00 698.35,-8.00"/>
        <lane id="m1_1" index="1" speed="33.33" length="698.35" shape="0.00,-4.80 698.35,-4.80"/>
        <lane id="m1_2" index="2" speed="33.33" length="698.35" shape="0.00,-1.60 698.35,-1.60"/>
    </edge>
    <edge id="m2" from="b" to="c" priority="-1">
        <lane id="m2_0" index="0" speed="33.33" length="497.00" shape="701.50,-4.80 1198.50,-4.80"/>
        <lane id="m2_1" index="1" speed="33.33" length="497.00" shape="701.50,-1.60 1198.50,-1.60"/>
    </edge>
    <edge id="m3" from="c" to="d" priority="-1">
        <lane id="m3_0" index="0" speed="33.33" length="294.38" acceleration="1" shape="1201.62,-8.00 1496.00,-8.00"/>
        <lane id="m3_1" index="1" speed="33.33" length="294.38" shape="1201.62,-4.80 1496.00,-4.80"/>
        <lane id="m3_2" index="2" speed="33.33" length="294.38" shape="1201.62,-1.60 1496.00,-1.60"/>
    </edge>
    <edge id="m4" from="d" to="e" priority="-1">
        <lane id="m4_0" index="0" speed="33.33" length="896.00" shape="1504.00,-4.80 2400.00,-4.80"/>
        <lane id="m4_1" index="1" speed="33.33" length="896.00" shape="1504.00,-1.60 2400.00,-1.60"/>
    </edge>

    <junction id="a" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-9.60"/>
    <junction id="b" type="priority" x="700.00" y="0.00" incLanes="m1_0 m1_1 m1_2" intLanes=":b_0_0 :b_1_0 :b_1_1" shape="701.50,0.00 701.50,-6.40 701.65,-6.56 701.34,-9.74 700.23,-9.64 699.85,-9.62 699.46,-9.61 698.99,-9.60 698.35,-9.60 698.35,0.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="c" type="priority" x="1200.00" y="0.00" incLanes="entry_0 m2_0 m2_1" intLanes=":c_0_0 :c_1_0 :c_1_1" shape="1201.62,0.00 1201.62,-9.60 1198.63,-9.71 1198.38,-6.52 1198.50,-6.40 1198.50,0.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="d" type="priority" x="1500.00" y="0.00" incLanes="m3_0 m3_1 m3_2" intLanes=":d_0_0 :d_0_1" shape="1504.00,0.00 1504.00,-6.40 1500.97,-7.23 1499.03,-8.77 1497.79,-9.36 1496.00,-9.60 1496.00,0.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="e" type="dead_end" x="2400.00" y="0.00" incLanes="m4_0 m4_1" intLanes="" shape="2400.00,-6.40 2400.00,0.00"/>
    <junction id="x" type="dead_end" x="1000.00" y="-150.00" incLanes="exit_0" intLanes="" shape="997.86,-152.38 1000.00,-150.00"/>
    <junction id="y" type="dead_end" x="850.00" y="-150.00" incLanes="" intLanes="" shape="850.00,-150.00 852.14,-152.38"/>

    <connection from="entry" to="m3" fromLane="0" toLane="0" via=":c_0_0" dir="s" state="M"/>
    <connection from="m1" to="exit" fromLane="0" toLane="0" via=":b_0_0" dir="s" state="M"/>
    <connection from="m1" to="m2" fromLane="1" toLane="0" via=":b_1_0" dir="s" state="M"/>
    <connection from="m1" to="m2" fromLane="2" toLane="1" via=":b_1_1" dir="s" state="M"/>
    <connection from="m2" to="m3" fromLane="0" toLane="1" via=":c_1_0" dir="s" state="M"/>
    <connection from="m2" to="m3" fromLane="1" toLane="2" via=":c_1_1" dir="s" state="M"/>
    <connection from="m3" to="m4" fromLane="1" toLane="0" via=":d_0_0" dir="s" state="M"/>
    <connection from="m3" to="m4" fromLane="2" toLane="1" via=":d_0_1" dir="s" state="M"/>

    <connection from=":b_0" to="exit" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":b_1" to="m2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":b_1" to="m2" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":c_0" to="m3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c_1" to="m3" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":c_1" to="m3" fromLane="1" toLane="2" dir="s" state="M"/>
    <connection from=":d_0" to="m4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":d_0" to="m4" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
