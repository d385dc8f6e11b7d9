# Exact bottleneck search on a grid: certified [lower, upper] (point masses, dim <= 3).
defaults:
  - grid_schema
  - _self_
name: grid
cells: 800
