# @package _global_
# sfx's default for the tori with the optimal estimator (measured in reports/bench):
# BIT* from the best certified seed path (sfx.seeds), half the budget lowering the
# bottleneck (sfx.refine). Plain BIT* (the paper's method): add `~tuned` to the command line.
estimator:
  seed_path: true
  refine: 0.5
