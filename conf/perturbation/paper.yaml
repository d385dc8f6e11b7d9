# The paper's protocol at pybullet's default physics: 8 trials per point (as the paper).
# Measured (2-core machine, shared): see quick.yaml; at 1/240 s, 50 solver iterations and
# the friction cone a trial costs ~2x the quick one in CPU (ball ~5 s, banana and tori
# ~85 s CPU for 400 s simulated): 16 points x 8 trials ~ 2.5 h CPU, ~1.3 h on 2 cores.
defaults:
  - default
  - _self_

name: paper
trials: 8
