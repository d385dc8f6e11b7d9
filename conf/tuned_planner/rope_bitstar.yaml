# @package _global_
# sfx's default for the rope with BIT*: batches of 100 samples (measured in reports/bench,
# section deformable). Plain settings: add `~tuned_planner`.
planner:
  samples_per_batch: 100
