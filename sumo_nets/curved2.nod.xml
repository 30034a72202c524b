<?xml version="1.0" encoding="UTF-8"?>
<!-- S-bend two-lane highway: 150 m straight, arcs of radius 300 m turning left 40 deg, right 80 deg,
     left 40 deg, then 1 km straight (about 1.77 km, five edges). Regenerate the .net.xml with ./build_nets.py -->
<nodes>
    <node id="n0" x="0.0000" y="0.0000" type="priority"/>
    <node id="n1" x="150.0000" y="0.0000" type="priority"/>
    <node id="n2" x="342.8363" y="70.1867" type="priority"/>
    <node id="n3" x="728.5088" y="70.1867" type="priority"/>
    <node id="n4" x="921.3451" y="0.0000" type="priority"/>
    <node id="n5" x="1921.3451" y="0.0000" type="priority"/>
</nodes>
