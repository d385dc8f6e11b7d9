# @package _global_
# sfx's default for the band with the compiled roadmap (estimator=roadmap), the
# configuration of the band study (fig-quan iv): from the best certified seed path
# (sfx.seeds: the band rolled over the rim), every sample in the roadmap, every local
# sample a block move (1 to n_b / 2 consecutive points moved, the rest held). Measured at
# 1 000 000 samples (seeds 0 and 1, 15-25 s a run on an AMD EPYC), against the best-known
# table of 3fdffda, n3-n9:
#   block_fraction 1.0: +0.2/+0.7, -1.6/-3.3, +7.9/+14.1, +4.3/+10.6, +10.4/+10.5,
#                       +0.5/-1.8, -3.2/+0.3 %
#   block_fraction 0 (every point moved): +0.9/-, +10.2/+9.6, +14.3/+24.6, +12.0/+18.2,
#                       +25.7/+14.4, +1.9/-, +6.7/+15.7 %; at 4 000 000 samples still
#                       +3.1 to +22.6 % on n4-n7.
#   block_fraction 0.5 (n5, n7 only): +24.9/+14.0, +16.1/+11.0 %.
# With half of 80 000 samples lowering the bottleneck instead (refine 0.5) n7 and n9
# stayed at 0.0766 and 0.1007 J; refine 0.05 at 1 000 000 samples added ~55 s a run for
# n7 +21.7 %. Plain roadmap: add `~tuned` to the command line.
estimator:
  seed_path: true
  block_fraction: 1.0
