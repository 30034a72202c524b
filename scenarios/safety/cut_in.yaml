# Crash test of the safety envelope: a car in the left lane cuts in 10 m ahead of the ego (bumper
# gap) and slows down. A scripted car, so that the cut-in happens at exactly this gap every time
# (SUMO's own LC2013 would choose its own moment); it ignores the ego like an inattentive driver.
name: safety_cut_in
description: A car 10 m ahead in the left lane changes into the ego's lane at t = 1 s (2 s manoeuvre) and slows to 25 m/s.
simulation: {step_s: 0.1, duration_s: 10.0, seed: 0}
road:
  net: ../../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 150.0, lane: 0, speed_mps: 32.0}
  driver: {type: hierarchical_3d}
humans:
  - id: cutter
    start: {s_m: 165.0, lane: 1, speed_mps: 32.0}
    driver:
      type: scripted
      max_accel_mps2: 3.0
      lane_change_duration_s: 2.0
      profile: [{t_s: 0.5, speed_mps: 32.0}, {t_s: 1.0, speed_mps: 25.0, lane: 0}]
success: {kind: no_collision}
