# @package _global_
# sfx's default for the band with the compiled roadmap (estimator=roadmap), the
# configuration of the band study (fig-quan iv): from the best certified seed path
# (sfx.seeds: the band rolled over the rim), every sample in the roadmap. Measured at
# 1 000 000 samples (seeds 0 and 1; 3-30 s a run): n3 0.1526-0.1532 J, n4 0.1079-0.1085,
# n5 0.0757-0.0764, n6 0.0759, n7 0.0752-0.0754, n9 0.0742 J. With half of 80 000 samples
# lowering the bottleneck instead (refine 0.5, this file's setting until it was measured
# against the longer best-known searches) n7 and n9 stayed at 0.0766 and 0.1007 J; BIT* +
# seed + refine (conf/tuned/band_optimal.yaml) at 200 iterations was 2.5-28 % above the
# best-known values. Plain roadmap: add `~tuned` to the command line.
estimator:
  seed_path: true
