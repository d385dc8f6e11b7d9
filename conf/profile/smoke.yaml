# Seconds: used by the tests.
defaults: [profile_schema, _self_]
name: smoke
time_s: 1.5
seeds: 2
instances: 2
