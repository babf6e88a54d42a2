# A held-out world: made after the defaults were chosen and never used to
# tune them (tests/bench/memory_figures.sh ... held_out). An L of a hall,
# a brick pillar, a side room and a lower room whose stripes look like the
# hall's; four posters.
name: gallery
cell_size: 0.5
map: |
  eeeeeeeeeee#ffff
  e.........e#f..f
  S.........T#f..U
  e....gg...e#f..f
  e....gg........f
  e.........e#f..f
  eeee..eeeee#ffff
  hhhh..hhhh######
  h........h######
  V........h######
  h........h######
  hhhhhhhhhh######
textures:
  '#': {pattern: noise, color: [150, 150, 150], color2: [100, 100, 100], seed: 3, per_cell: true}
  e: {pattern: stripes, color: [200, 180, 120], color2: [120, 100, 60], seed: 31, per_cell: true}
  f: {pattern: checker, color: [90, 90, 160], color2: [200, 200, 220], seed: 32, per_cell: true}
  g: {pattern: bricks, color: [120, 70, 50], color2: [200, 190, 170], seed: 33, per_cell: true}
  h: {pattern: stripes, color: [198, 178, 118], color2: [118, 98, 58], seed: 31, per_cell: true}
  S: {pattern: poster, color: [20, 20, 20], color2: [250, 80, 80], seed: 41}
  T: {pattern: poster, color: [20, 20, 20], color2: [80, 250, 80], seed: 42}
  U: {pattern: poster, color: [20, 20, 20], color2: [80, 80, 250], seed: 43}
  V: {pattern: poster, color: [20, 20, 20], color2: [250, 250, 80], seed: 44}
lighting:
  ambient: 0.4
  falloff: 0.1
  floor: [90, 90, 100]
  ceiling: [220, 210, 200]
start: {x: 1, y: 1, heading: 0}
places:
  hall: {x: 3, y: 2, heading: 0}
