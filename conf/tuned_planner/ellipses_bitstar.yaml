# @package _global_
# sfx's default for the 2D ellipses with BIT* (measured in reports/bench): batches of 100
# samples reach 2 % of the exact value sooner than 1000 (the studies' setting, kept for
# them: 3 random instances x 4 seeds, median 0.11 s against 0.22 s with 300) at the same
# C-bar after 3-10 s. Plain settings: add `~tuned_planner`.
planner:
  samples_per_batch: 100
