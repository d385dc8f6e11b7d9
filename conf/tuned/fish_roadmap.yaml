# @package _global_
# sfx's default for the fish with the compiled roadmap (estimator=roadmap), the
# configuration of fig-qual's first series: from the best certified seed path (sfx.seeds:
# the fish lifted by the least height that clears its way and slid off), every sample in
# the roadmap. Measured at fish D (frame 69, seeds 0 and 1): 0.733-0.734 J at 20000 samples
# (3 s) and 0.724-0.726 J at 60000 (7.6 s), where BIT* + seed + refine at 120 iterations
# gave 0.903-0.907 J; half the samples lowering the bottleneck instead (refine 0.5) took
# 12 s for 20000 samples. At fish B none of them left the scripted slide (0.81-0.82 J).
# Plain roadmap: add `~tuned` to the command line.
estimator:
  seed_path: true
