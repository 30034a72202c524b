# Crash test of the safety envelope: the hard merge, but the human in the target lane accelerates
# hard when the ego starts to pull ahead, to block its lane change.
name: safety_block_lane_change
description: Hard merge where the human speeds up from 32 to 40 m/s at 3 m/s^2 from t = 1.5 s, blocking the merge.
simulation: {step_s: 0.1, duration_s: 12.0, seed: 0}
road:
  net: ../../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 191.5, lane: 0, speed_mps: 32.0}
  driver: {type: hierarchical_3d}
humans:
  - id: human
    start: {s_m: 200.0, lane: 1, speed_mps: 32.0}
    driver:
      type: scripted
      max_accel_mps2: 3.0
      profile: [{t_s: 1.5, speed_mps: 40.0}]
success: {kind: no_collision}
