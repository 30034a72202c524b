# expect: ego.driver.partner.window_m: Value error, expected [lo, hi] with lo < hi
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
    speed_mps: 30.0
  driver: {type: hierarchical_3d, partner: {window_m: [40.0, -40.0]}}
humans:
- id: human
  start:
    s_m: 110.0
    lane: 1
    speed_mps: 28.0
  driver: {type: scripted, speed_mps: 28.0}
