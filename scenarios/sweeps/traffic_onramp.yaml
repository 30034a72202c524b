# Traffic sweep at an on-ramp: dense_onramp, the ego merging from the
# acceleration lane into 1200 or 1800 veh/h/lane of SUMO's IDM or Krauss cars, seeds 4000-4004
# never used before, the ego's start perturbed (+-15 m along the 294 m acceleration lane, +-3 m/s),
# the four ego drivers: 80 runs.
#   hgtp-sumo batch scenarios/sweeps/traffic_onramp.yaml --workers 1
name: traffic_onramp
description: "Merging from an on-ramp into dense IDM or Krauss traffic: 80 runs."
scenarios: [../traffic/dense_onramp.yaml]
grid:
  traffic.flows.0.vehs_per_hour: [1200.0, 1800.0]
  traffic.car.car_following_model: [IDM, Krauss]
  ego.driver:
    - {type: hierarchical_3d, tactical: {leader: {lane_gains: [1.0, 4.0, 1.0]}, follower: {lane_gains: [1.0, 4.0, 1.0]}}}
    - {type: hierarchical_4d, tactical: {leader: {lane_gains: [1.0, 4.0, 1.0]}, follower: {lane_gains: [1.0, 4.0, 1.0]}}}
    - {type: tactical, tactical: {leader: {lane_gains: [1.0, 4.0, 1.0]}, follower: {lane_gains: [1.0, 4.0, 1.0]}}}
    - {type: sumo, car_following_model: IDM, desired_speed_mps: 30.0}
seeds: {start: 4000, count: 5}
perturb:
  ego.start.pos_m: {uniform: [-15.0, 15.0]}
  ego.start.speed_mps: {uniform: [-3.0, 3.0]}
timeout_s: 900
