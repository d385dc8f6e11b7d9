# Default of `nox -s reproduce`: every figure on a 2-core machine.
defaults: [profile_schema, _self_]
name: quick
time_s: 2.0
seeds: 4
instances: 4
