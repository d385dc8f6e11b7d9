# @package _global_
# sfx's default for the hook with the optimal estimator (reports/bench): BIT* from the
# best certified seed path (sfx.seeds), half the budget lowering the found path's
# bottleneck (sfx.refine). Frame B, 30 s x 5 seeds: +0.31 % mean error against +0.65 %
# with refine 0.3 alone and +5.2 % for plain BIT*.
# Plain BIT* (the paper's method): add `~tuned` to the command line.
estimator:
  seed_path: true
  refine: 0.5
