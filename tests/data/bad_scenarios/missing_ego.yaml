# expect: ego: required key is missing
name: bad
simulation:
  duration_s: 2.0
  seed: 0
road:
  net: ../../../sumo_nets/highway2.net.xml
humans:
- id: human
  start:
    s_m: 110.0
    lane: 1
    speed_mps: 28.0
  driver:
    type: scripted
    speed_mps: 28.0
