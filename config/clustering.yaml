# engram-clustering defaults: BSOC with 1024 nodes and Ward's merge rule,
# over histograms of oriented gradients on a 3x3 grid (blurred 2.3 px first) with each cell's
# chroma (the configuration that holds up best under camera noise, lighting
# drift and a body that never stops at exactly the same spot; see README,
# "Realistic perception"). After 250 spin-away-and-back pairs of views
# (memory.whiten_pairs; about 1300 exploring steps) the features are
# whitened by how views of one place vary (the map is kept in the memory file).
loop:
  period_us: 20000
  release: data          # a cycle as soon as a frame arrives (and at least every period)
memory:
  clusterer: bsoc
  # memory.nodes is not set here: the clustering and the planner read the
  # same key, declared once (default 1024). Set it for both at once, with
  # ENGRAM_MEMORY_NODES in the launch files or --set memory.nodes=N on both.
  bsoc_merge: ward
features:
  kind: hog
  width: 3
  height: 3
