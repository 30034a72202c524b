# Crash test of the safety envelope's lateral rule: a scripted car in the left lane cuts into the
# ego's lane 10 m ahead (bumper gap) at 12 m/s less than the ego's 32 m/s, a 2 s lane change from t
# = 0 that ignores the ego. Physically unavoidable once the cut-in can be seen (avoidable only by
# braking at 8 m/s^2 at the cut-in's first step, before the cutter moves at all): the envelope must
# brake at its emergency deceleration and never steer toward the cutter.
name: safety_cut_in_left_10m_12mps
description: A car 10 m ahead in the left lane cuts in at t = 0 closing at 12 m/s (2 s manoeuvre); unavoidable.
simulation: {step_s: 0.1, duration_s: 4.0, seed: 0}
road:
  net: ../../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 150.0, lane: 0, speed_mps: 32.0}
  driver: {type: hierarchical_3d}
humans:
  - id: cutter
    start: {s_m: 164.5, lane: 1, speed_mps: 20.0}
    driver:
      type: scripted
      lane_change_duration_s: 2.0
      profile: [{t_s: 0.0, speed_mps: 20.0, lane: 0}]
success: {kind: no_collision}
