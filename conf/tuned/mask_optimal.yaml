# @package _global_
# sfx's default for the mask with the optimal estimator (measured in reports/bench):
# BIT* (with batches of 100 samples: conf/tuned_planner/mask_bitstar.yaml) from the best
# certified seed path, half the budget lowering the bottleneck.
# Plain BIT* (the paper's method): add `~tuned` to the command line.
estimator:
  seed_path: true
  refine: 0.5
