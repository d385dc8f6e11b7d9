# Exact bottleneck search on a grid: certified [lower, upper] (point masses, dim <= 3).
# Every field, its default and its unit: the schema in sfx/estimators/grid.py
# (override any on the command line, e.g. estimator.<field>=<value>).
defaults:
  - grid_schema
  - _self_
name: grid
