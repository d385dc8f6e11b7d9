# The cut tori encircling the handle plate of bowl S (fig-phys iii); e / (m g) in dm.
# Every field, its default and its unit: the schemas in sfx/scenarios/tori.py and
# sfx/scenarios/bowl.py (override any on the command line, e.g. scenario.cuts=[45,120]).
defaults:
  - tori_schema
  - _self_
name: tori
