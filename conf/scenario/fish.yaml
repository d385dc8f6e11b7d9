# A 10-link fish (15 DoF, gravity + torsion springs, Eq. 1) swept into a dustpan-like shovel
# and scooped off a table: figure fig-qual bottom (70 frames). See sfx/scenarios/fish.py.
# Every field, its default and its unit: the schema in sfx/scenarios/fish.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - fish_schema
  - _self_
name: fish
