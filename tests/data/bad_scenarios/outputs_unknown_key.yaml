# expect: outputs.trip_info: unknown key
name: bad_outputs_key
road: {net: ../../../sumo_nets/highway2.net.xml}
ego: {id: ego, start: {s_m: 100.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}
humans:
  - {id: human, start: {s_m: 150.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
outputs: {trip_info: true}
