# The paper's budgets (appendix: 8 runs of 10 s per gamma); meant for a cluster.
defaults: [profile_schema, _self_]
name: paper
time_s: 10.0
seeds: 1
instances: 8   # one 10 s run per instance, as the paper (8 runs per gamma)
fixed_time_s: 10.0
fixed_seeds: 16
