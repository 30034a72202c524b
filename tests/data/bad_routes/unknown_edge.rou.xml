<?xml version="1.0" encoding="UTF-8"?>
<routes>
    <route id="r" edges="highway nowhere"/>
    <vehicle id="v0" route="r" depart="0"/>
</routes>
