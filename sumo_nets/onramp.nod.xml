<?xml version="1.0" encoding="UTF-8"?>
<!-- On-ramp merge: a two-lane highway along +x (left border of the road on y = 0); from x = 600 m
     to x = 900 m an acceleration lane on the right, fed by a ramp from the south-west, ends at
     x = 900 m. Regenerate the .net.xml with ./build_nets.py -->
<nodes>
    <node id="a" x="0.0" y="0.0" type="priority"/>
    <node id="b" x="600.0" y="0.0" type="priority"/>
    <node id="c" x="900.0" y="0.0" type="priority"/>
    <node id="d" x="2000.0" y="0.0" type="priority"/>
    <node id="r" x="300.0" y="-60.0" type="priority"/>
</nodes>
