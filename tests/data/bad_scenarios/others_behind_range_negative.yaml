# expect: ego.driver.tactical.others.behind_range_m: Input should be greater than 0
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
  driver: {type: hierarchical_3d, tactical: {preset: paper, others: {behind_range_m: -30.0}}}
humans:
- id: human
  start:
    s_m: 110.0
    lane: 1
    speed_mps: 28.0
  driver: {type: scripted, speed_mps: 28.0}
