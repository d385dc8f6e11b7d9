# @package _global_
# sfx's default for the mask with the compiled roadmap (estimator=roadmap), the
# configuration of fig-qual's first series: from the best certified seed path (sfx.seeds:
# the strap pulled off the ear), every sample in the roadmap, half of the local samples a
# block move (1 to 3 of the 6 free strap points, consecutive, moved; the rest held). Measured at 300 000
# samples (seeds 0 and 1, 8-12 s a run on an AMD EPYC) against the best-known table of
# 3fdffda, frames 32, 36, 40 and D (43):
#   block_fraction 0.5: -3.9/-10.8, -1.8/-2.6, -1.7/-6.3, -3.6/-2.8 %
#   block_fraction 1.0: -6.2/-9.5, -5.6/-5.3, -6.5/-5.9, +1.1/+1.1 %
#   block_fraction 0 (every point moved): D +9.5 % (both seeds); at 1 000 000 samples
#                       (38 s a run) D +1.6/+2.7 %, frame 40 -0.4/-0.5 %.
# BIT* + seed + refine at 120 iterations stayed at 0.066-0.088 J at D; half the samples
# lowering the bottleneck instead (refine 0.5) gave 0.034-0.038 J at 60000 samples in
# 17-19 s. Plain roadmap: add `~tuned` to the command line.
estimator:
  seed_path: true
  block_fraction: 0.5
