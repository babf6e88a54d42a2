# engram-actuator defaults: the sim driver in the default world.
loop:
  period_us: 10000
  release: data          # apply a command as soon as it arrives (the watchdog runs every period)
actuator:
  driver: sim
  watchdog_s: 0.5
