name: curved_hard_merge
description: >
  The paper's hard merge on the S-bend net (radius 300 m, 18 edges): the ego in the right lane
  8.5 m behind the human must merge into the left lane ahead of her.
simulation: {step_s: 0.1, duration_s: 15.0, seed: 0}
road:
  net: ../sumo_nets/curved2.net.xml
  from_edge: s0
  to_edge: s4
ego:
  id: ego
  start: {s_m: 191.5, lane: 0, speed_mps: 32.0}
  driver: {type: hierarchical_3d}
humans:
  - id: human
    start: {s_m: 200.0, lane: 1, speed_mps: 32.0}
    driver: {type: optimizer}
success: {kind: ahead_in_lane}
