# engram-planner defaults: a decision every 100 ms.
loop:
  period_us: 100000
  release: data          # decide as soon as a percept arrives (and at least every period)
# memory.nodes (the memory's capacity) is the clustering's key, declared
# once (default 1024): set it for both at once (ENGRAM_MEMORY_NODES in the
# launch files). A planner whose value differs from the running memory's
# exits 1 naming both.
planner:
  actions: 3
  mode: idle
