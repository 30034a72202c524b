name: onramp_merge
description: >
  On-ramp merge: the ego starts in the acceleration lane (lane 0 of edge 'merge', which ends
  after 300 m) 8.5 m behind a human in the right through lane; it must merge into her lane ahead
  of her before its lane ends. Success: the ego ends ahead of the human in her lane (lanes are
  counted at each car's s: her lane is lane 1 on 'merge' and lane 0 on 'out'), no collision.
simulation: {step_s: 0.1, duration_s: 12.0, seed: 0}
road:
  net: ../sumo_nets/onramp.net.xml
  route: [merge, out]
ego:
  id: ego
  start: {edge: merge, lane: 0, pos_m: 30.0, speed_mps: 32.0}
  driver:
    type: hierarchical_3d
    tactical:
      preset: paper
      leader: {lane_gains: [1.0, 4.0, 1.0]}
      follower: {lane_gains: [1.0, 4.0, 1.0]}
humans:
  - id: human
    start: {s_m: 38.5, lane: 1, speed_mps: 32.0}
    driver:
      type: optimizer
      tactical:
        preset: paper
        leader: {lane_gains: [1.0, 4.0, 1.0]}
        follower: {lane_gains: [1.0, 4.0, 1.0]}
success: {kind: ahead_in_lane}
