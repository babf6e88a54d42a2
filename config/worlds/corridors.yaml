# corridors: a loop of corridors around two blocks, with dead ends; a
# different layout and different walls from `default`, for held-out evaluation.
name: corridors
cell_size: 0.5
map: |
  wwwwwwwwwwwwwww
  w.............w
  w.kkk.wwwww.w.w
  w.k...wS..w.w.w
  w.kkk.www.w...w
  w...T.....w.w.w
  wwwwwwwwwwwwwww
textures:
  w: {pattern: noise, color: [150, 150, 140], color2: [90, 110, 120], seed: 31, per_cell: true}
  k: {pattern: checker, color: [200, 170, 60], color2: [60, 50, 40], seed: 32, per_cell: true}
  S: {pattern: poster, color: [20, 20, 20], color2: [90, 220, 120], seed: 33}
  T: {pattern: poster, color: [20, 20, 20], color2: [220, 90, 90], seed: 34}
lighting:
  ambient: 0.3
  falloff: 0.1
  floor: [90, 90, 100]
  ceiling: [190, 200, 210]
start: {x: 1, y: 1, heading: 0}
