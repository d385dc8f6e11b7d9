# A rigid frozen fish (0.30 m, 0.40 kg; 6 DoF, E = m g z) lying on a table, pierced by a
# fishing hook through its gill and lifted (16 frames of a pybullet simulation).
# Geometry and sizes (m, kg, s): sfx/scenarios/hookfish.py.
# Every field, its default and its unit: the schema in sfx/scenarios/hookfish.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - hookfish_schema
  - _self_
name: hookfish
