<?xml version="1.0" encoding="UTF-8"?>
<!-- A motorway laid out the way an OSM import gives it (netconvert's default 3.2 m lanes, edges
     along +x with the road's left border on y = 0): three lanes from a to b, an exit (one-lane
     ramp) leaving from the right lane at b, so the two through lanes shift from index 1, 2 to 0, 1;
     an entry (one-lane ramp) joining at c on an acceleration lane added on the right (indices shift
     back), which ends at d. Regenerate the .net.xml with ./build_nets.py -->
<nodes>
    <node id="a" x="0.0" y="0.0" type="priority"/>
    <node id="b" x="700.0" y="0.0" type="priority"/>
    <node id="c" x="1200.0" y="0.0" type="priority"/>
    <node id="d" x="1500.0" y="0.0" type="priority"/>
    <node id="e" x="2400.0" y="0.0" type="priority"/>
    <node id="x" x="1000.0" y="-150.0" type="priority"/>
    <node id="y" x="850.0" y="-150.0" type="priority"/>
</nodes>
