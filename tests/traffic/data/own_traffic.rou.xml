<?xml version="1.0" encoding="UTF-8"?>
<!-- A user's own traffic: two vTypes and a flow of each on the highway2long net. -->
<routes>
    <vType id="slowbus" length="12.0" width="2.5" maxSpeed="20.0" accel="1.0" decel="4.0" sigma="0" carFollowModel="IDM"/>
    <vType id="fast_car" length="4.5" width="1.8" maxSpeed="36.0" sigma="0" carFollowModel="IDM"/>
    <route id="main" edges="highway"/>
    <flow id="own" type="fast_car" route="main" begin="0" end="1000" vehsPerHour="1200" departLane="1" departSpeed="max"/>
    <flow id="bus" type="slowbus" route="main" begin="0" end="1000" vehsPerHour="600" departLane="0" departSpeed="max"/>
</routes>
