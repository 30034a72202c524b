name: highway3_merge
description: >
  The paper's hard merge on the three-lane highway (two edges, 3.7 m lanes): the ego in the middle
  lane 8.5 m behind the human in the left lane must merge into her lane ahead of her; the merge
  happens across the junction between the edges (s = 1000 m). The 3D game is played on the
  middle and left lanes (her lane is the table's left lane). Success: the ego ends ahead of the
  human in the left lane (lane 2), no collision.
simulation: {step_s: 0.1, duration_s: 15.0, seed: 0}
road:
  net: ../sumo_nets/highway3.net.xml
  route: [h3a, h3b]
ego:
  id: ego
  start: {s_m: 891.5, lane: 1, speed_mps: 32.0}
  driver:
    type: hierarchical_3d
    tactical:
      preset: paper
      leader: {lane_gains: [1.0, 1.0, 4.0]}
      follower: {lane_gains: [1.0, 1.0, 4.0]}
humans:
  - id: human
    start: {s_m: 900.0, lane: 2, speed_mps: 32.0}
    driver:
      type: optimizer
      tactical:
        preset: paper
        leader: {lane_gains: [1.0, 1.0, 4.0]}
        follower: {lane_gains: [1.0, 1.0, 4.0]}
success: {kind: ahead_in_lane, lane: 2}
