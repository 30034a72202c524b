# Dense traffic at an on-ramp (a real junction): the highway in -> merge -> out (2 km)
# carries 1500 veh/h/lane on its two through lanes, 20 % trucks; the ego starts in the acceleration
# lane (lane 0 of 'merge', which ends 294 m later) at the traffic's speed and must merge into the
# through traffic before its lane ends, then cover 1.2 km in all without a collision it is part of.
name: dense_onramp
description: Ego merges from an acceleration lane into dense traffic (1500 veh/h/lane, 20 % trucks).
simulation: {step_s: 0.1, duration_s: 90.0, seed: 0}
road:
  net: ../../sumo_nets/onramp.net.xml
  route: [in, merge, out]
ego:
  id: ego
  start: {edge: merge, lane: 0, pos_m: 20.0, speed_mps: 25.0}
  driver:
    type: hierarchical_3d
    tactical:
      leader: {lane_gains: [1.0, 4.0, 1.0]}
      follower: {lane_gains: [1.0, 4.0, 1.0]}
traffic:
  warmup_s: 80.0
  flows:
    - {id: main, vehs_per_hour: 1500, lanes: [0, 1]}
  truck_share: 0.2
  car: {desired_speed_mps: 30.0, desired_speed_dev_mps: 2.0}
  truck: {desired_speed_mps: 23.0, desired_speed_dev_mps: 1.0, length_m: 12.0, width_m: 2.5, max_speed_mps: 25.0,
          accel_mps2: 1.0, decel_mps2: 4.0, tau_s: 1.5}
success: {kind: distance, distance_m: 1200.0}
outputs: {plot: true, tripinfo: true, statistics: true}
