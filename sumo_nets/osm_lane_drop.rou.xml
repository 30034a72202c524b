<?xml version="1.0" encoding="UTF-8"?>
<!-- Demand on osm_lane_drop.net.xml: through traffic (onto n4, whose right lane is a bus lane),
     cars leaving by the off-ramp and cars joining from the on-ramp, some of them leaving again;
     each flow with equal headways. -->
<routes>
    <route id="through" edges="n1 n2 n3 n4"/>
    <route id="exit" edges="n1 n2 n3 offramp"/>
    <route id="entry" edges="onramp n2 n3 n4"/>
    <route id="entry_exit" edges="onramp n2 n3 offramp"/>
    <flow id="through" route="through" begin="0" end="200" vehsPerHour="1500" departLane="best" departSpeed="max"/>
    <flow id="entry" route="entry" begin="1" end="200" vehsPerHour="300" departLane="best" departSpeed="max"/>
    <flow id="exit" route="exit" begin="2" end="200" vehsPerHour="360" departLane="best" departSpeed="max"/>
    <flow id="entry_exit" route="entry_exit" begin="3" end="200" vehsPerHour="180" departLane="best" departSpeed="max"/>
</routes>
