# A 2D snap lock: a key with an elastic snap arm (4 DoF: x, y, heading, arm angle;
# E = 1/2 k a^2 only) inserted, latched, released by a pin and withdrawn (28 frames).
# Sizes of a plastic snap-fit clip (m; k = 0.32 N m/rad): sfx/scenarios/snaplock.py.
# Every field, its default and its unit: the schema in sfx/scenarios/snaplock.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - snaplock_schema
  - _self_
name: snaplock
