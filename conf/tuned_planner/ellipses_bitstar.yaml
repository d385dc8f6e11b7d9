# @package _global_
# sfx's default for the 2D ellipses with BIT* (measured in reports/bench):
# BIT* batches of 300 samples reach 2 % of the exact value sooner than 1000 (the studies'
# setting, kept for them) at the same C-bar after 10 s. Plain settings: add `~tuned_planner`.
planner:
  samples_per_batch: 300
