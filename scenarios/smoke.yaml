# A short two-car run with non-planning drivers: the README's first command runs it.
name: smoke
description: Constant-speed ego in the right lane passes a scripted 28 m/s human in the left lane.
simulation:
  duration_s: 5.0
  seed: 0
road:
  net: ../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 100.0, lane: 0, speed_mps: 32.0}
  driver: {type: constant}
humans:
  - id: human
    start: {s_m: 110.0, lane: 1, speed_mps: 28.0}
    driver: {type: scripted, speed_mps: 28.0}
success:
  kind: ahead_in_lane
  lane: 0
