# @package _global_
# sfx's default for the band with the compiled roadmap (estimator=roadmap), the
# configuration of the band study (fig-quan iv): from the best certified seed path
# (sfx.seeds), half the samples lowering the bottleneck (sfx.refine). Measured at the
# quick profile's 80000 samples: within 2.4 % of the committed best-known value at every
# n_b = 3..9, where BIT* + seed + refine (conf/tuned/band_optimal.yaml) at 200 iterations
# was 2.5-28 % above it (reports/band/fig-quan-iv); the roadmap without refinement for 20 s
# went lower at n_b = 7 and 9 (reports/bench). Plain roadmap: add `~tuned` to the command line.
estimator:
  seed_path: true
  refine: 0.5
