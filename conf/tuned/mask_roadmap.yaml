# @package _global_
# sfx's default for the mask with the compiled roadmap (estimator=roadmap), the
# configuration of fig-qual's first series: from the best certified seed path (sfx.seeds:
# the strap pulled off the ear), every sample in the roadmap. Measured at mask D (frame 43,
# seeds 0 and 1): 0.032-0.035 J at 150000 samples and 0.031-0.032 J at 400000 (about 7 s),
# where BIT* + seed + refine at 120 iterations stayed at 0.066-0.088 J; half the samples
# lowering the bottleneck instead (refine 0.5) gave 0.034-0.038 J at 60000 samples in 17-19 s.
# Plain roadmap: add `~tuned` to the command line.
estimator:
  seed_path: true
