# expect: success.kind: Input should be 'ahead_in_lane', 'no_collision' or 'distance'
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
    s_m: 110.0
    lane: 1
    speed_mps: 28.0
  driver:
    type: scripted
    speed_mps: 28.0
success:
  kind: win
