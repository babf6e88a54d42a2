# default: four rooms around a cross of doorways. Walls with per_cell: true
# vary from cell to cell (shade and marks), as real walls do. Rooms A (top
# left) and C (bottom left) are built of the same red brick, so their places
# look alike; posters P, Q and R are landmarks that tell places apart.
name: default
cell_size: 0.5
map: |
  aaPaa#bbQbb
  a....#....b
  P....#....b
  a.........b
  ##.####.###
  c....#....d
  c.........R
  c....#....d
  ccccc#ddddd
textures:
  '#': {pattern: stripes, color: [200, 200, 190], color2: [120, 120, 110], seed: 1, per_cell: true}
  a: {pattern: bricks, color: [160, 60, 40], color2: [210, 200, 190], seed: 11, per_cell: true}
  c: {pattern: bricks, color: [165, 62, 42], color2: [210, 200, 190], seed: 11, per_cell: true}
  b: {pattern: stripes, color: [40, 70, 170], color2: [220, 220, 240], seed: 12, per_cell: true}
  d: {pattern: checker, color: [40, 140, 60], color2: [230, 230, 200], seed: 13, per_cell: true}
  P: {pattern: poster, color: [30, 30, 30], color2: [240, 220, 80], seed: 21}
  Q: {pattern: poster, color: [30, 30, 30], color2: [80, 200, 240], seed: 22}
  R: {pattern: poster, color: [30, 30, 30], color2: [240, 120, 200], seed: 23}
lighting:
  ambient: 0.35
  falloff: 0.08
  floor: [110, 95, 80]
  ceiling: [215, 215, 225]
start: {x: 1, y: 1, heading: 0}
places:
  room_a: {x: 2, y: 2, heading: 0}
  room_b: {x: 7, y: 2, heading: 4}
  room_c: {x: 2, y: 6, heading: 0}
  room_d: {x: 7, y: 6, heading: 2}
