<?xml version="1.0" encoding="UTF-8"?>
<!-- A curved two-lane motorway as an OSM import gives it (3.2 m lanes): at q a one-lane entry adds a
     lane on the right that runs on (the through lanes shift from index 0, 1 to 1, 2); at r the left
     lane is dropped; the road then bends through a long curve to s, where a one-lane exit leaves
     from the right lane (which also runs on) and a bus lane (passenger cars may not use it) starts
     on the right. Regenerate the .net.xml with ./build_nets.py -->
<nodes>
    <node id="p" x="0.0" y="0.0" type="priority"/>
    <node id="q" x="600.0" y="0.0" type="priority"/>
    <node id="r" x="1200.0" y="0.0" type="priority"/>
    <node id="s" x="2300.0" y="-450.0" type="priority"/>
    <node id="t" x="2800.0" y="-950.0" type="priority"/>
    <node id="w" x="250.0" y="-160.0" type="priority"/>
    <node id="z" x="2300.0" y="-800.0" type="priority"/>
</nodes>
