<?xml version="1.0" encoding="UTF-8"?>
<!-- Demand on osm_exit_entry.net.xml: through traffic, cars leaving by the exit and cars joining
     from the entry, each flow with equal headways (so its vehicles' departures are known before
     SUMO runs). SUMO's default car, speedFactor 1 with its default spread. -->
<routes>
    <route id="through" edges="m1 m2 m3 m4"/>
    <route id="exit" edges="m1 exit"/>
    <route id="entry" edges="entry m3 m4"/>
    <flow id="through" route="through" begin="0" end="200" vehsPerHour="1800" departLane="best" departSpeed="max"/>
    <flow id="entry" route="entry" begin="1" end="200" vehsPerHour="360" departLane="best" departSpeed="max"/>
    <flow id="exit" route="exit" begin="2" end="200" vehsPerHour="360" departLane="best" departSpeed="max"/>
</routes>
