# expect: humans.0.start: vehicle overlaps ego at the start
name: bad
simulation:
  duration_s: 2.0
  seed: 0
road:
  net: ../../../sumo_nets/highway2.net.xml
ego:
  id: ego
  start:
    s_m: 100.0
    lane: 0
    speed_mps: 32.0
  driver:
    type: constant
humans:
- id: human
  start:
    s_m: 103.0
    lane: 0
    speed_mps: 28.0
  driver:
    type: scripted
    speed_mps: 28.0
