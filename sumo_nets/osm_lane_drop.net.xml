<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-24T15:00:02.905317+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="osm_lane_drop.nod.xml"/>
        <edge-files value="osm_lane_drop.edg.xml"/>
        <connection-files value="osm_lane_drop.con.xml"/>
    </input>

    <output>
        <output-file value="osm_lane_drop.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="0.00,-950.00,2800.00,0.00" origBoundary="0.00,-950.00,2800.00,0.00" projParameter="!"/>

    <edge id=":q_0" function="internal">
        <lane id=":q_0_0" index="0" speed="25.00" length="3.15" shape="598.51,-8.15 599.44,-8.06 600.08,-8.02 600.72,-8.00 601.65,-8.00"/>
    </edge>
    <edge id=":q_1" function="internal">
        <lane id=":q_1_0" index="0" speed="27.78" length="3.15" shape="598.50,-4.80 601.65,-4.80"/>
        <lane id=":q_1_1" index="1" speed="27.78" length="3.15" shape="598.50,-1.60 601.65,-1.60"/>
    </edge>
    <edge id=":r_0" function="internal">
        <lane id=":r_0_0" index="0" speed="27.78" length="8.00" shape="1196.00,-8.00 1204.00,-8.00"/>
        <lane id=":r_0_1" index="1" speed="27.78" length="8.00" shape="1196.00,-4.80 1204.00,-4.80"/>
    </edge>
    <edge id=":s_0" function="internal">
        <lane id=":s_0_0" index="0" speed="12.06" length="9.59" shape="2296.14,-456.05 2297.66,-458.39 2298.31,-460.22 2298.44,-462.23 2298.40,-465.08"/>
    </edge>
    <edge id=":s_1" function="internal">
        <lane id=":s_1_0" index="0" speed="27.78" length="9.73" shape="2296.14,-456.05 2298.18,-458.04 2300.09,-458.83 2302.10,-459.52 2304.45,-461.24"/>
        <lane id=":s_1_1" index="1" speed="27.78" length="9.73" shape="2298.71,-454.15 2300.67,-456.03 2302.52,-456.74 2304.46,-457.36 2306.72,-458.98"/>
    </edge>

    <edge id="n1" from="p" to="q" priority="-1">
        <lane id="n1_0" index="0" speed="27.78" length="598.50" shape="0.00,-4.80 598.50,-4.80"/>
        <lane id="n1_1" index="1" speed="27.78" length="598.50" shape="0.00,-1.60 598.50,-1.60"/>
    </edge>
    <edge id="n2" from="q" to="r" priority="-1">
        <lane id="n2_0" index="0" speed="27.78" length="594.35" acceleration="1" shape="601.65,-8.00 1196.00,-8.00"/>
        <lane id="n2_1" index="1" speed="27.78" length="594.35" shape="601.65,-4.80 1196.00,-4.80"/>
        <lane id="n2_2" index="2" speed="27.78" length="594.35" shape="601.65,-1.60 1196.00,-1.60"/>
    </edge>
    <edge id="n3" from="r" to="s" priority="-1" shape="1200.00,-3.20 1500.00,-3.20 1750.00,-25.00 1950.00,-90.00 2150.00,-250.00 2300.00,-453.20">
        <lane id="n3_0" index="0" speed="27.78" length="1262.93" shape="1204.00,-8.00 1499.79,-8.00 1749.04,-29.73 1947.68,-94.29 2146.51,-253.36 2296.14,-456.05"/>
        <lane id="n3_1" index="1" speed="27.78" length="1262.93" shape="1204.00,-4.80 1499.93,-4.80 1749.68,-26.58 1949.23,-91.43 2148.84,-251.12 2298.71,-454.15"/>
    </edge>
    <edge id="n4" from="s" to="t" priority="-1">
        <lane id="n4_0" index="0" allow="bus" speed="27.78" length="696.01" shape="2302.19,-463.51 2794.34,-955.66"/>
        <lane id="n4_1" index="1" speed="27.78" length="696.01" shape="2304.45,-461.24 2796.61,-953.39"/>
        <lane id="n4_2" index="2" speed="27.78" length="696.01" shape="2306.72,-458.98 2798.87,-951.13"/>
    </edge>
    <edge id="offramp" from="s" to="z" priority="-1">
        <lane id="offramp_0" index="0" speed="22.22" length="334.92" shape="2298.40,-465.08 2298.40,-800.00"/>
    </edge>
    <edge id="onramp" from="w" to="q" priority="-1" shape="250.00,-160.00 400.00,-60.00 520.00,-14.00 600.00,-6.40">
        <lane id="onramp_0" index="0" speed="22.22" length="386.71" shape="250.89,-161.33 400.74,-61.43 520.37,-15.57 598.51,-8.15"/>
    </edge>

    <junction id="p" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-6.40"/>
    <junction id="q" type="priority" x="600.00" y="0.00" incLanes="onramp_0 n1_0 n1_1" intLanes=":q_0_0 :q_1_0 :q_1_1" shape="601.65,0.00 601.65,-9.60 600.54,-9.61 600.15,-9.62 599.76,-9.64 599.29,-9.68 598.66,-9.74 598.36,-6.56 598.50,-6.40 598.50,0.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="r" type="priority" x="1200.00" y="0.00" incLanes="n2_0 n2_1 n2_2" intLanes=":r_0_0 :r_0_1" shape="1204.00,-3.20 1204.00,-9.60 1196.00,-9.60 1196.00,0.00 1199.03,-0.83 1200.97,-2.37 1202.21,-2.96">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="s" type="priority" x="2300.00" y="-450.00" incLanes="n3_0 n3_1" intLanes=":s_0_0 :s_1_0 :s_1_1" shape="2307.85,-457.85 2301.06,-464.64 2300.47,-464.21 2300.27,-464.22 2300.12,-464.36 2300.03,-464.65 2300.00,-465.08 2296.80,-465.08 2296.84,-461.88 2296.75,-460.73 2296.45,-459.66 2295.85,-458.47 2294.85,-457.00 2300.00,-453.20 2302.52,-455.32 2303.73,-455.69 2304.98,-456.03 2306.34,-456.64">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="t" type="dead_end" x="2800.00" y="-950.00" incLanes="n4_0 n4_1 n4_2" intLanes="" shape="2793.21,-956.79 2800.00,-950.00"/>
    <junction id="w" type="dead_end" x="250.00" y="-160.00" incLanes="" intLanes="" shape="250.00,-160.00 251.78,-162.66"/>
    <junction id="z" type="dead_end" x="2300.00" y="-800.00" incLanes="offramp_0" intLanes="" shape="2296.80,-800.00 2300.00,-800.00"/>

    <connection from="n1" to="n2" fromLane="0" toLane="1" via=":q_1_0" dir="s" state="M"/>
    <connection from="n1" to="n2" fromLane="1" toLane="2" via=":q_1_1" dir="s" state="M"/>
    <connection from="n2" to="n3" fromLane="0" toLane="0" via=":r_0_0" dir="s" state="M"/>
    <connection from="n2" to="n3" fromLane="1" toLane="1" via=":r_0_1" dir="s" state="M"/>
    <connection from="n3" to="offramp" fromLane="0" toLane="0" via=":s_0_0" dir="R" state="M"/>
    <connection from="n3" to="n4" fromLane="0" toLane="1" via=":s_1_0" dir="s" state="M"/>
    <connection from="n3" to="n4" fromLane="1" toLane="2" via=":s_1_1" dir="s" state="M"/>
    <connection from="onramp" to="n2" fromLane="0" toLane="0" via=":q_0_0" dir="s" state="M"/>

    <connection from=":q_0" to="n2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":q_1" to="n2" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":q_1" to="n2" fromLane="1" toLane="2" dir="s" state="M"/>
    <connection from=":r_0" to="n3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":r_0" to="n3" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":s_0" to="offramp" fromLane="0" toLane="0" dir="R" state="M"/>
    <connection from=":s_1" to="n4" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":s_1" to="n4" fromLane="1" toLane="2" dir="s" state="M"/>

</net>
