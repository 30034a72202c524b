# expect: humans.0.start.speed_mps: a SUMO-driven vehicle cannot start above its driver.max_speed_mps (20)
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
    type: sumo
    max_speed_mps: 20.0
