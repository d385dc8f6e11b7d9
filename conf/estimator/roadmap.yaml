# Compiled bottleneck roadmap (gamma = 0): budget.iterations = samples drawn (deterministic).
# Every field, its default and its unit: the schema in sfx/estimators/roadmap.py
# (override any on the command line, e.g. estimator.<field>=<value>).
defaults:
  - roadmap_schema
  - _self_
name: roadmap
