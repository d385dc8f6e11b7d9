# Default of `nox -s reproduce`: every figure on a 2-core machine.
defaults: [profile_schema, _self_]
name: quick
time_s: 5.0
seeds: 2
instances: 4
fixed_time_s: 10.0
fixed_seeds: 8
