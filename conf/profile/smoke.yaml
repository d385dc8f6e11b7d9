# Seconds: used by the tests.
defaults: [profile_schema, _self_]
name: smoke
time_s: 3.0
seeds: 1
instances: 2
fixed_time_s: 2.0
fixed_seeds: 2
