<?xml version="1.0" encoding="UTF-8"?>
<!-- S-bend two-lane highway: 150 m straight, arcs of radius 300 m turning left 40 deg, right 80 deg,
     left 40 deg, then 1 km straight (about 1.77 km). Each arc is cut into edges of about 50 m at its
     shape points (18 edges): libsumo's moveToXY scans every shape point of the lanes near the car, so
     short edges keep it cheap (sim/session.py). Regenerate the .net.xml with ./build_nets.py -->
<nodes>
    <node id="n0" x="0.0000" y="0.0000" type="priority"/>
    <node id="n1" x="150.0000" y="0.0000" type="priority"/>
    <node id="c1n1" x="199.6372" y="4.1349" type="priority"/>
    <node id="c1n2" x="252.6060" y="18.0922" type="priority"/>
    <node id="c1n3" x="302.1541" y="41.4480" type="priority"/>
    <node id="n2" x="342.8363" y="70.1867" type="priority"/>
    <node id="c2n1" x="383.5185" y="98.9253" type="priority"/>
    <node id="c2n2" x="433.0665" y="122.2811" type="priority"/>
    <node id="c2n3" x="486.0353" y="136.2384" type="priority"/>
    <node id="c2n4" x="535.6726" y="140.3733" type="priority"/>
    <node id="c2n5" x="585.3098" y="136.2384" type="priority"/>
    <node id="c2n6" x="638.2786" y="122.2811" type="priority"/>
    <node id="c2n7" x="687.8266" y="98.9253" type="priority"/>
    <node id="n3" x="728.5088" y="70.1867" type="priority"/>
    <node id="c3n1" x="769.1911" y="41.4480" type="priority"/>
    <node id="c3n2" x="818.7391" y="18.0922" type="priority"/>
    <node id="c3n3" x="871.7079" y="4.1349" type="priority"/>
    <node id="n4" x="921.3451" y="0.0000" type="priority"/>
    <node id="n5" x="1921.3451" y="0.0000" type="priority"/>
</nodes>
