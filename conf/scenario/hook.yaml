# Rigid ring (torus of 24 capsules, 6 DoF, m g = 1: E = z) dropped onto a J hook:
# figure fig-quan i-1, ii (27 frames), iii (frame B). See sfx/scenarios/hook.py.
# Every field, its default and its unit: the schema in sfx/scenarios/hook.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - hook_schema
  - _self_
name: hook
