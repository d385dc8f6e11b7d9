# The paper's budgets (appendix: 8 runs of 10 s per gamma); meant for a cluster.
defaults: [profile_schema, _self_]
name: paper
time_s: 10.0
seeds: 8
instances: 8
fixed_time_s: 10.0
fixed_seeds: 16
