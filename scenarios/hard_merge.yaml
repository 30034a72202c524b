# Fisac et al. (ICRA 2019) case study, authors' settings: both cars at 32 m/s along the road,
# the human in the left lane, 3.7 m lanes, 15 s at 10 Hz. Gap = ego minus human, front to front
# (equal car lengths, so also centre to centre): -8.5 m.
# Planner, human model, beta and influence are switchable: --set ego.driver.type=tactical,
# --set humans.0.driver.type=follower, --set ego.driver.strategic.beta=0.3, ...
name: hard_merge
description: Ego in the right lane 8.5 m behind the human must merge into the left lane ahead of her.
simulation:
  step_s: 0.1
  duration_s: 15.0
  seed: 0
road:
  net: ../sumo_nets/highway2.net.xml
ego:
  id: ego
  start: {s_m: 191.5, lane: 0, speed_mps: 32.0}
  driver: {type: hierarchical_3d}
humans:
  - id: human
    start: {s_m: 200.0, lane: 1, speed_mps: 32.0}
    driver: {type: optimizer}
success:
  kind: ahead_in_lane   # the description: ego ends ahead of the human in the left lane (lane 1,
  lane: 1               # whichever lane she ends in), without collision
