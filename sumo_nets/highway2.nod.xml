<?xml version="1.0" encoding="UTF-8"?>
<!-- Straight two-lane highway: 2 km along +x. Regenerate the .net.xml with ./build_nets.py -->
<nodes>
    <node id="start" x="0.0" y="0.0" type="priority"/>
    <node id="end" x="2000.0" y="0.0" type="priority"/>
</nodes>
