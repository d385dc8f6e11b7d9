# Seconds: one trial, three short levels (0, 0.03, 0.06) of three configurations, the
# quick physics. For tests and CI; its numbers mean nothing.
defaults:
  - quick
  - _self_

name: smoke
trials: 1
tau_step: 0.03
configs_per_level: 3
tau_max: 0.06
dwell_s: 0.1
settle_s: 0.2
