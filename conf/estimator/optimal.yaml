# Energy-biased optimal search (Eq. 6); gamma > 0: hybrid cost c_e + gamma c_l (appendix).
# Every field, its default and its unit: the schema in sfx/estimators/optimal.py
# (override any on the command line, e.g. estimator.<field>=<value>).
defaults:
  - optimal_schema
  - _self_
name: optimal
