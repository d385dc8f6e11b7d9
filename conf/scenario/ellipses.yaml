# Appendix 2D benchmark: point mass (m g = 1), unit box, start (0,0), goal (1,0).
defaults:
  - ellipses_schema
  - _self_
name: ellipses
instance: fixed        # fixed | random | given
instance_seed: 0
ellipses: null         # [[cx, cy, rx, ry], ...] sets a given instance
mass: 1.0
g: 1.0
resolution: null
