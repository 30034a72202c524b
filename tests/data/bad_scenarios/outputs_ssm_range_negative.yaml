# expect: outputs.ssm_range_m: Input should be greater than 0 (got -5.0)
name: bad_ssm_range
road: {net: ../../../sumo_nets/highway2.net.xml}
ego: {id: ego, start: {s_m: 100.0, lane: 0, speed_mps: 30.0}, driver: {type: constant}}
humans:
  - {id: human, start: {s_m: 150.0, lane: 1, speed_mps: 30.0}, driver: {type: constant}}
outputs: {ssm: true, ssm_range_m: -5.0}
