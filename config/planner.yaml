# engram-planner defaults: a decision every 100 ms.
loop:
  period_us: 100000
  release: data          # decide as soon as a percept arrives (and at least every period)
memory:
  nodes: 1024             # must match engram-clustering's memory.nodes
planner:
  actions: 3
  mode: idle
