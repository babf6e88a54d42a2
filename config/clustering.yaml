# engram-clustering defaults: BSOC with 512 nodes, 32x24 grey features
# (the configuration that reaches its goals in both simulated worlds).
loop:
  period_us: 20000
  release: data          # a cycle as soon as a frame arrives (and at least every period)
memory:
  clusterer: bsoc
  nodes: 512
features:
  width: 32
  height: 24
  color: grey
