# @package _global_
# sfx's default for the snap lock with the optimal estimator (reports/bench): BIT* from the
# best certified seed path (the planar model's bend-translate-turn motions, sfx.seeds),
# nine tenths of the budget lowering the found path's bottleneck (sfx.refine): BIT*'s
# uniform samples rarely land in the 0.4 mm channel, the refinement walks the arm's
# deflection down along it. Latched frame B, 8000 iterations: +12 % above the sweep.
# Plain BIT* (the paper's method): add `~tuned` to the command line.
estimator:
  seed_path: true
  refine: 0.9
