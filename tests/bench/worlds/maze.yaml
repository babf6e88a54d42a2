# A held-out world: made after the defaults were chosen and never used to
# tune them (tests/bench/memory_figures.sh ... held_out). A maze of one
# brick wallpaper with two posters: look-alike places everywhere.
name: maze
cell_size: 0.5
map: |
  mmmmmmmmmmmm
  m....m.....m
  m.mm.m.mmm.m
  m.m......m.X
  m.m.mmmm.m.m
  m...m..m...m
  mmm.m..m.mmm
  Y......m...m
  m.mmmm.mmm.m
  m..........m
  mmmmmmmmmmmm
textures:
  m: {pattern: bricks, color: [140, 130, 120], color2: [200, 195, 185], seed: 51, per_cell: true}
  X: {pattern: poster, color: [20, 20, 20], color2: [240, 160, 40], seed: 61}
  Y: {pattern: poster, color: [20, 20, 20], color2: [40, 160, 240], seed: 62}
lighting:
  ambient: 0.35
  falloff: 0.08
  floor: [100, 95, 90]
  ceiling: [210, 210, 220]
start: {x: 1, y: 1, heading: 0}
places:
  corner: {x: 10, y: 9, heading: 0}
