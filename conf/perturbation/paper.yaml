# The paper's protocol at pybullet's default physics (1/240 s, 50 solver iterations,
# friction cone, 48 sectors, 0.05 mm): 8 trials per point, as the paper.
# Measured, trial 0 in bowl S (CPU s / simulated s; shared 2-core machine): ball 8.8 / 138,
# tape roll 31 / 253, banana 159 / 394, torus 45 300 / 700 (2.3-16 s simulated per CPU s).
# Estimate for 16 points x 8 trials: ~3.2 h CPU, ~1.6 h on 2 idle cores (a cluster job).
defaults:
  - default
  - _self_

name: paper
trials: 8
tau_step: 0.03               # -, the protocol (quick is coarser)
configs_per_level: 10        # -, the protocol
