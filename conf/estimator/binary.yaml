# Binary search (Algo. 2); its e- is a probabilistic lower bound.
# Every field, its default and its unit: the schema in sfx/estimators/binary.py
# (override any on the command line, e.g. estimator.<field>=<value>).
defaults:
  - binary_schema
  - _self_
name: binary
