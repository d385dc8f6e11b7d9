# Elastic band (hair tie) around a conical frustum (wrist): figure fig-quan iv.
# One frame per band size n_b (labels n3..n9); reference 1/2 k n_b (s2 - s1)^2.
# Every field, its default and its unit: the schema in sfx/scenarios/band.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - band_schema
  - _self_
name: band
