# A small room with a sealed cell beside it (7, 2): the robot can see into it
# only in a goal image, never go there. For the integration tests.
name: closed
map: |
  ##########
  #....#ZZZ#
  #....#Z.Z#
  #....#ZZZ#
  ##########
textures:
  '#': {pattern: bricks, color: [150, 70, 50], color2: [200, 200, 190], seed: 5, per_cell: true}
  Z: {pattern: poster, color: [20, 20, 20], color2: [250, 240, 60], seed: 77, per_cell: true}
start: {x: 1, y: 1, heading: 0}
