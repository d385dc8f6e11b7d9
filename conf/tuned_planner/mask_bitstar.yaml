# @package _global_
# sfx's default for the mask with BIT*: batches of 100 samples (with 1000, BIT* found
# nothing in 5 s on the resting frames). Plain settings: add `~tuned_planner`.
planner:
  samples_per_batch: 100
