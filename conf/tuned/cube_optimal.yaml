# @package _global_
# sfx's default for the Rubik cube with the optimal estimator (reports/bench): BIT* from
# the best certified seed path -- the scene's scripted lift-slide-drop escapes: the rigid
# body's generic lift runs into the covering gripper -- and half the budget lowering the
# bottleneck. Proved cages stay at inf (no path exists). Plain BIT* (the paper's method):
# add `~tuned` to the command line.
estimator:
  seed_path: true
  refine: 0.5
