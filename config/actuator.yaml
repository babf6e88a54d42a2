# engram-actuator defaults: the sim driver in the default world.
loop:
  period_us: 10000
actuator:
  driver: sim
  watchdog_s: 0.5
