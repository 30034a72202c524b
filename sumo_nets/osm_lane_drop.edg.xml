<?xml version="1.0" encoding="UTF-8"?>
<!-- No lane width: the default 3.2 m. n3's edge line runs 3.2 m right of the nodes so that its two
     lanes line up with n2's lanes 0 and 1 (the dropped left lane n2_2 ends at r); n4's lane 0 is a
     bus lane. -->
<edges>
    <edge id="n1" from="p" to="q" numLanes="2" speed="27.78"/>
    <edge id="n2" from="q" to="r" numLanes="3" speed="27.78"/>
    <edge id="n3" from="r" to="s" numLanes="2" speed="27.78"
          shape="1200.0,-3.2 1500.0,-3.2 1750.0,-25.0 1950.0,-90.0 2150.0,-250.0 2300.0,-453.2"/>
    <edge id="n4" from="s" to="t" numLanes="3" speed="27.78">
        <lane index="0" allow="bus"/>
    </edge>
    <edge id="onramp" from="w" to="q" numLanes="1" speed="22.22" shape="250.0,-160.0 400.0,-60.0 520.0,-14.0 600.0,-6.4"/>
    <edge id="offramp" from="s" to="z" numLanes="1" speed="22.22"/>
</edges>
