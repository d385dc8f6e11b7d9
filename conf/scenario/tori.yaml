# Tori with a sector cut away, resting in bowl S (fig-phys iii); e / (m g) in dm.
# Geometry: sfx/scenarios/tori.py (bowls from sfx/scenarios/bowl.py). Lengths m, masses kg.
# Every field, its default and its unit: the schema in sfx/scenarios/tori.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - tori_schema
  - _self_
name: tori
