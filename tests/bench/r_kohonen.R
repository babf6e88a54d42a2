# Reference figure for `engram-bench som`: microseconds per online update of
# the R kohonen package's som() on data of the same shape (64 nodes as an
# 8x8 grid, 3072 dims, seeded uniform data in [0, 1]).
# Run: Rscript tests/bench/r_kohonen.R [updates]   (Debian: r-cran-kohonen)
suppressMessages(library(kohonen))
args <- commandArgs(trailingOnly = TRUE)
updates <- if (length(args) > 0) as.integer(args[1]) else 20000
set.seed(1)
n <- 500
x <- matrix(runif(n * 3072), nrow = n)
rlen <- max(1, updates %/% n)
t <- system.time(som(x, grid = somgrid(8, 8, "rectangular"), rlen = rlen, mode = "online"))[["elapsed"]]
cat(sprintf('{"bench": "r-kohonen-som", "nodes": 64, "dims": 3072, "updates": %d, "us_per_update": %.2f}\n',
            rlen * n, 1e6 * t / (rlen * n)))
