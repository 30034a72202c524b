# Crash test of the safety envelope: a stopped car in the ego's lane is hidden behind a car that
# the ego follows; that car swerves into the left lane 2 s before it would reach the obstacle.
# The planner plays its game with the nearest car only; the envelope checks every car in range.
name: safety_stopped_car
description: Ego follows a car at 30 m/s; a car stands still 230 m ahead in the same lane; the car ahead swerves left at t = 5 s.
simulation: {step_s: 0.1, duration_s: 15.0, seed: 0}
road:
  net: ../../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 100.0, lane: 0, speed_mps: 30.0}
  driver: {type: hierarchical_3d}
humans:
  - id: lead
    start: {s_m: 125.0, lane: 0, speed_mps: 30.0}
    driver:
      type: scripted
      lane_change_duration_s: 2.0
      profile: [{t_s: 5.0, speed_mps: 30.0, lane: 1}]
      avoid: {enabled: false}   # the late swerve is the test: no braking for the stopped car first
  - id: stopped
    start: {s_m: 330.0, lane: 0, speed_mps: 0.0}
    driver: {type: scripted, speed_mps: 0.0}
success: {kind: no_collision}
