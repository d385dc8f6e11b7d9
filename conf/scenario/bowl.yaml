# Objects resting in bowls S/M/L on a robot flange (fig-phys ii); e / (m g) in dm.
# Geometry and frame generation: sfx/scenarios/bowl.py. Lengths m, masses kg.
# Every field, its default and its unit: the schema in sfx/scenarios/bowl.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - bowl_schema
  - _self_
name: bowl
