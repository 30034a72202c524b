<?xml version="1.0" encoding="UTF-8"?>
<!-- Straight three-lane highway: 2 km along +x, two edges joined at x = 1000 m. Regenerate the .net.xml with ./build_nets.py -->
<nodes>
    <node id="start" x="0.0" y="0.0" type="priority"/>
    <node id="mid" x="1000.0" y="0.0" type="priority"/>
    <node id="end" x="2000.0" y="0.0" type="priority"/>
</nodes>
