# Crash test of the safety envelope: the car ahead in the ego's lane brakes at 6 m/s^2 to a stop.
# The planners model at most one car and none of them models a car that stops for no reason; the
# envelope must keep the ego behind her (or let it pass her in the free lane).
name: safety_lead_brakes
description: Lead car 25 m ahead (bumper gap 20.5 m) at 30 m/s brakes at 6 m/s^2 to a standstill at t = 3 s.
simulation: {step_s: 0.1, duration_s: 12.0, seed: 0}
road:
  net: ../../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 150.0, lane: 0, speed_mps: 30.0}
  driver: {type: hierarchical_3d}
humans:
  - id: lead
    start: {s_m: 175.0, lane: 0, speed_mps: 30.0}
    driver:
      type: scripted
      max_accel_mps2: 6.0
      profile: [{t_s: 3.0, speed_mps: 0.0}]
success: {kind: no_collision}
