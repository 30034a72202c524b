# The case that motivated the safety envelope: the overtaking with a SUMO IDM human who
# never changes lane, the hierarchical 4D ego, seed 7007 and a perturbed start. Without the
# envelope the ego accelerates into her back at 12.8 s (its game predicts that she yields).
name: safety_idm_no_yield
description: Overtaking against SUMO's IDM driver (no lane changes); without the envelope the 4D ego rear-ends her.
simulation: {step_s: 0.1, duration_s: 15.0, seed: 7007}
road:
  net: ../../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 179.58162083191556, lane: 1, speed_mps: 30.965183190240303}
  driver: {type: hierarchical_4d}
humans:
  - id: human
    start: {s_m: 200.0, lane: 1, speed_mps: 32.09231893666562}
    driver: {type: sumo, car_following_model: IDM, desired_speed_mps: 34.0, lane_changing: false}
success: {kind: no_collision}
