# @package _global_
# sfx's default for the fish on a hook with the optimal estimator (reports/bench): BIT*
# from the best certified seed path -- here the scene's scripted escapes (lift and slide
# off the point; the path through x*_max where it certifies): the rigid body's generic
# lifts run the loop into the wire -- and half the budget lowering the bottleneck.
# Plain BIT* (the paper's method) finds no path on this frame within 1000 iterations:
# add `~tuned` to the command line to see it.
estimator:
  seed_path: true
  refine: 0.5
