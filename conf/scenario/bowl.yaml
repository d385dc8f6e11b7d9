# The paper's physical experiment: four objects in the printed bowls S/M/L with their
# handle (fig-phys ii); e / (m g) in dm. Geometry: sfx/bowls (measured facts), exact
# collision test (backend sdf). Every field, its default and its unit: the schema in
# sfx/scenarios/bowl.py (override any on the command line, e.g. scenario.frame_set=settled).
defaults:
  - bowl_schema
  - _self_
name: bowl
