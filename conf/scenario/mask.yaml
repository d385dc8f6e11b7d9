# Mask strap hooked behind an ear (figure fig-qual top): open band, 6 free points, 18 DoF.
# Geometry (head sphere, D-shaped auricle of capsules, mask edge) is fixed in sfx/scenarios/mask.py.
# Every field, its default and its unit: the schema in sfx/scenarios/mask.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - mask_schema
  - _self_
name: mask
