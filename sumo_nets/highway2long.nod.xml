<?xml version="1.0" encoding="UTF-8"?>
<!-- Straight two-lane highway: 3 km along +x, for traffic scenarios (the ego covers 2 km after
     traffic has filled the road). Regenerate the .net.xml with ./build_nets.py -->
<nodes>
    <node id="start" x="0.0" y="0.0" type="priority"/>
    <node id="end" x="3000.0" y="0.0" type="priority"/>
</nodes>
