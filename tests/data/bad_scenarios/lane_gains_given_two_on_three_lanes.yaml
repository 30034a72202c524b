# expect: ego.driver.tactical.leader.lane_gains: expected 3 entries
name: bad
road: {net: ../../../sumo_nets/highway3.net.xml, route: [h3a, h3b]}
ego: {id: ego, start: {s_m: 100.0, lane: 1, speed_mps: 30.0}, driver: {type: hierarchical_3d, tactical: {leader: {lane_gains: [1.0, 4.0]}}}}
humans: [{id: human, start: {s_m: 130.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}]
