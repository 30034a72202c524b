<?xml version="1.0" encoding="UTF-8"?>
<!-- Two 3.7 m lanes centred on y = 0 (lane 0, the rightmost, at y = -1.85 m); speed limit 50 m/s
     as on highway2 (the traffic's desired speeds are set by its flows, not by the net). -->
<edges>
    <edge id="highway" from="start" to="end" numLanes="2" speed="50.0" width="3.7" spreadType="center"/>
</edges>
