# expect: ego.driver.partner.switch_hold_s: Input should be greater than or equal to 0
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
  driver: {type: tactical, partner: {switch_hold_s: -1.0}}
humans:
- id: human
  start:
    s_m: 110.0
    lane: 1
    speed_mps: 28.0
  driver: {type: scripted, speed_mps: 28.0}
