<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-14T21:54:01.784582+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="onramp.nod.xml"/>
        <edge-files value="onramp.edg.xml"/>
        <connection-files value="onramp.con.xml"/>
    </input>

    <output>
        <output-file value="onramp.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="0.00,-60.00,2000.00,0.00" origBoundary="0.00,-60.00,2000.00,0.00" projParameter="!"/>

    <edge id=":b_0" function="internal">
        <lane id=":b_0_0" index="0" speed="40.00" length="3.17" width="3.70" shape="598.51,-9.40 599.44,-9.31 600.09,-9.27 600.73,-9.25 601.67,-9.25"/>
    </edge>
    <edge id=":b_1" function="internal">
        <lane id=":b_1_0" index="0" speed="50.00" length="3.17" width="3.70" shape="598.50,-5.55 601.67,-5.55"/>
        <lane id=":b_1_1" index="1" speed="50.00" length="3.17" width="3.70" shape="598.50,-1.85 601.67,-1.85"/>
    </edge>
    <edge id=":c_0" function="internal">
        <lane id=":c_0_0" index="0" speed="50.00" length="8.00" width="3.70" shape="896.00,-5.55 904.00,-5.55"/>
        <lane id=":c_0_1" index="1" speed="50.00" length="8.00" width="3.70" shape="896.00,-1.85 904.00,-1.85"/>
    </edge>

    <edge id="in" from="a" to="b" priority="-1">
        <lane id="in_0" index="0" speed="50.00" length="598.50" width="3.70" shape="0.00,-5.55 598.50,-5.55"/>
        <lane id="in_1" index="1" speed="50.00" length="598.50" width="3.70" shape="0.00,-1.85 598.50,-1.85"/>
    </edge>
    <edge id="merge" from="b" to="c" priority="-1">
        <lane id="merge_0" index="0" speed="50.00" length="294.33" width="3.70" acceleration="1" shape="601.67,-9.25 896.00,-9.25"/>
        <lane id="merge_1" index="1" speed="50.00" length="294.33" width="3.70" shape="601.67,-5.55 896.00,-5.55"/>
        <lane id="merge_2" index="2" speed="50.00" length="294.33" width="3.70" shape="601.67,-1.85 896.00,-1.85"/>
    </edge>
    <edge id="out" from="c" to="d" priority="-1">
        <lane id="out_0" index="0" speed="50.00" length="1096.00" width="3.70" shape="904.00,-5.55 2000.00,-5.55"/>
        <lane id="out_1" index="1" speed="50.00" length="1096.00" width="3.70" shape="904.00,-1.85 2000.00,-1.85"/>
    </edge>
    <edge id="ramp" from="r" to="b" priority="-1" shape="300.00,-60.00 450.00,-30.00 560.00,-11.10 600.00,-7.40">
        <lane id="ramp_0" index="0" speed="30.00" length="302.89" width="3.70" shape="300.36,-61.81 450.34,-31.82 560.24,-12.94 598.51,-9.40"/>
    </edge>

    <junction id="a" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-7.40"/>
    <junction id="b" type="priority" x="600.00" y="0.00" incLanes="ramp_0 in_0 in_1" intLanes=":b_0_0 :b_1_0 :b_1_1" shape="601.67,0.00 601.67,-11.10 600.56,-11.11 600.17,-11.12 599.78,-11.14 599.31,-11.18 598.68,-11.24 598.34,-7.55 598.50,-7.40 598.50,0.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="c" type="priority" x="900.00" y="0.00" incLanes="merge_0 merge_1 merge_2" intLanes=":c_0_0 :c_0_1" shape="904.00,0.00 904.00,-7.40 900.95,-8.36 899.05,-10.14 897.82,-10.83 896.00,-11.10 896.00,0.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="d" type="dead_end" x="2000.00" y="0.00" incLanes="out_0 out_1" intLanes="" shape="2000.00,-7.40 2000.00,0.00"/>
    <junction id="r" type="dead_end" x="300.00" y="-60.00" incLanes="" intLanes="" shape="300.00,-60.00 300.73,-63.63"/>

    <connection from="in" to="merge" fromLane="0" toLane="1" via=":b_1_0" dir="s" state="M"/>
    <connection from="in" to="merge" fromLane="1" toLane="2" via=":b_1_1" dir="s" state="M"/>
    <connection from="merge" to="out" fromLane="1" toLane="0" via=":c_0_0" dir="s" state="M"/>
    <connection from="merge" to="out" fromLane="2" toLane="1" via=":c_0_1" dir="s" state="M"/>
    <connection from="ramp" to="merge" fromLane="0" toLane="0" via=":b_0_0" dir="s" state="M"/>

    <connection from=":b_0" to="merge" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":b_1" to="merge" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":b_1" to="merge" fromLane="1" toLane="2" dir="s" state="M"/>
    <connection from=":c_0" to="out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":c_0" to="out" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
