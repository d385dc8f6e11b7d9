# Conservative search (Algo. 1): RRT within a shrinking sublevel set.
# Every field, its default and its unit: the schema in sfx/estimators/conservative.py
# (override any on the command line, e.g. estimator.<field>=<value>).
defaults:
  - conservative_schema
  - _self_
name: conservative
