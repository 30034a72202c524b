<?xml version="1.0" encoding="UTF-8"?>
<routes>
    <vType id="car" length="4.5"/>
    <route id="r" edges="highway"/>
    <flow id="f" type="car" route="r" begin="0" end="100" vehsPerHour="600"/>
    <flow id="g" type="lorry" route="r" begin="0" end="100" vehsPerHour="300"/>
</routes>
