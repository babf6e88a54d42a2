# engram-camera defaults. Sources: v4l2:/dev/video0, file:PATH, sim:WORLD, pattern.
loop:
  period_us: 50000        # 20 frames per second
camera:
  width: 160
  height: 120
