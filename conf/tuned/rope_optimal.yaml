# @package _global_
# sfx's default for the rope with the optimal estimator (measured in reports/bench, section
# deformable): the planner from the best certified seed path (the scenario's scripted escape
# among them), half the budget lowering the bottleneck. Plain planner (the paper's method):
# add `~tuned` to the command line.
estimator:
  seed_path: true
  refine: 0.5
