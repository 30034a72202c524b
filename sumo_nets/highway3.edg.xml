<?xml version="1.0" encoding="UTF-8"?>
<!-- Three 3.7 m lanes centred on y = 0, speed limit 50 m/s. -->
<edges>
    <edge id="h3a" from="start" to="mid" numLanes="3" speed="50.0" width="3.7" spreadType="center"/>
    <edge id="h3b" from="mid" to="end" numLanes="3" speed="50.0" width="3.7" spreadType="center"/>
</edges>
