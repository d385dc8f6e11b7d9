# A Rubik cube (57 mm, 0.09 kg; 6 DoF, E = m g z) held in one Robotiq-like gripper's palm,
# covered by a second (a cage), both turned horizontal, the cover opened (18 frames).
# Geometry and sizes (m, kg, s): sfx/scenarios/cube.py.
# Every field, its default and its unit: the schema in sfx/scenarios/cube.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - cube_schema
  - _self_
name: cube
