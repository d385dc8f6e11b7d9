# Appendix 2D benchmark: point mass (m g = 1), unit box, start (0,0), goal (1,0).
# Every field, its default and its unit: the schema in sfx/scenarios/ellipses.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - ellipses_schema
  - _self_
name: ellipses
