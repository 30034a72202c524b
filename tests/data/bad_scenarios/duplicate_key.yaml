# expect: duplicated key 'seed'
name: bad
simulation:
  seed: 1
  seed: 2
road: {net: ../../../sumo_nets/highway2.net.xml}
