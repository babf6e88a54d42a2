# photos: four rooms whose walls are real photographs (Debian's opencv-doc
# sample images, installed by deploy/setup.sh), one photo per wall id, the
# same on every cell of that wall, as wallpaper or a repeated poster is. So
# look-alike places exist: along one wall every cell shows the same picture,
# and rooms A and C share their wallpaper (fruits) as two rooms of one house
# might. Only the posters (baboon, building, butterfly) and the room layout
# tell some places apart.
name: photos
cell_size: 0.5
map: |
  aaPaa#bbQbb
  a....#....b
  a....#....b
  a.........b
  ##.####.###
  c....#....d
  c.........R
  c....#....d
  ccccc#ddddd
textures:
  '#': {image: /usr/share/doc/opencv-doc/examples/data/board.jpg}
  a: {image: /usr/share/doc/opencv-doc/examples/data/fruits.jpg}
  c: {image: /usr/share/doc/opencv-doc/examples/data/fruits.jpg}
  b: {image: /usr/share/doc/opencv-doc/examples/data/home.jpg}
  d: {image: /usr/share/doc/opencv-doc/examples/data/orange.jpg}
  P: {image: /usr/share/doc/opencv-doc/examples/data/baboon.jpg}
  Q: {image: /usr/share/doc/opencv-doc/examples/data/building.jpg}
  R: {image: /usr/share/doc/opencv-doc/examples/data/butterfly.jpg}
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
