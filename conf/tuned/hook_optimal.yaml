# @package _global_
# sfx's default for the hook with the optimal estimator (measured in reports/bench):
# BIT* with 30 % of the budget lowering the found path's bottleneck.
# Plain BIT* (the paper's method): add `~tuned` to the command line.
estimator:
  refine: 0.3
