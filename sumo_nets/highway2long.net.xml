<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-15T00:35:03.920987+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="highway2long.nod.xml"/>
        <edge-files value="highway2long.edg.xml"/>
    </input>

    <output>
        <output-file value="highway2long.net.xml"/>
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

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,3000.00,0.00" origBoundary="0.00,0.00,3000.00,0.00" projParameter="!"/>

    <edge id="highway" from="start" to="end" priority="-1" spreadType="center">
        <lane id="highway_0" index="0" speed="50.00" length="3000.00" width="3.70" shape="0.00,-1.85 3000.00,-1.85"/>
        <lane id="highway_1" index="1" speed="50.00" length="3000.00" width="3.70" shape="0.00,1.85 3000.00,1.85"/>
    </edge>

    <junction id="end" type="dead_end" x="3000.00" y="0.00" incLanes="highway_0 highway_1" intLanes="" shape="3000.00,-3.70 3000.00,3.70"/>
    <junction id="start" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,3.70 0.00,-3.70"/>

</net>
