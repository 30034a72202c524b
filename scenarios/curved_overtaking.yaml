name: curved_overtaking
description: >
  The paper's overtaking on the S-bend net (radius 300 m, 18 edges): both cars at 32 m/s in the
  left lane, the ego 19.9 m behind; success when the ego ends ahead of the human in her lane.
simulation: {step_s: 0.1, duration_s: 15.0, seed: 0}
road:
  net: ../sumo_nets/curved2.net.xml
  from_edge: s0
  to_edge: s4
ego:
  id: ego
  start: {s_m: 180.1, lane: 1, speed_mps: 32.0}
  driver: {type: hierarchical_3d}
humans:
  - id: human
    start: {s_m: 200.0, lane: 1, speed_mps: 32.0}
    driver: {type: optimizer}
success: {kind: ahead_in_lane}
