# Crash test of the safety envelope's lateral rule: a scripted car in the right lane cuts into the
# ego's lane 5 m ahead (bumper gap) at 3 m/s less than the ego's 32 m/s, a 2 s lane change from t =
# 0 that ignores the ego. Avoidable: with the envelope no planner may touch it.
name: safety_cut_in_right_5m_3mps
description: A car 5 m ahead in the right lane cuts in at t = 0 closing at 3 m/s (2 s manoeuvre); avoidable.
simulation: {step_s: 0.1, duration_s: 4.0, seed: 0}
road:
  net: ../../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 150.0, lane: 1, speed_mps: 32.0}
  driver: {type: hierarchical_3d}
humans:
  - id: cutter
    start: {s_m: 159.5, lane: 0, speed_mps: 29.0}
    driver:
      type: scripted
      lane_change_duration_s: 2.0
      profile: [{t_s: 0.0, speed_mps: 29.0, lane: 1}]
success: {kind: no_collision}
