name: onramp_from_ramp
description: >
  On-ramp merge starting ON the ramp: the road is the highway (in -> merge -> out); the ego has its
  own route (ramp -> merge -> out) and starts on the ramp 40 m before it joins the acceleration
  lane (merge lane 0, which ends 300 m later); a human drives the right through lane beside it. The
  ego must merge into her lane ahead of her before its lane ends. On the ramp the ego is seen in
  the highway's frame (the projection onto its reference line, beside the road). Success: the ego
  ends ahead of the human in her lane (lanes counted at each car's s), no collision.
simulation: {step_s: 0.1, duration_s: 14.0, seed: 0}
road:
  net: ../sumo_nets/onramp.net.xml
  route: [in, merge, out]
ego:
  id: ego
  route: [ramp, merge, out]
  start: {edge: ramp, lane: 0, pos_m: 262.0, speed_mps: 30.0}
  driver:
    type: hierarchical_3d
    tactical:
      preset: paper
      leader: {lane_gains: [1.0, 4.0, 1.0]}
      follower: {lane_gains: [1.0, 4.0, 1.0]}
humans:
  - id: human
    start: {s_m: 575.0, lane: 0, speed_mps: 32.0}
    driver:
      type: optimizer
      tactical:
        preset: paper
        leader: {lane_gains: [1.0, 4.0, 1.0]}
        follower: {lane_gains: [1.0, 4.0, 1.0]}
success: {kind: ahead_in_lane}
