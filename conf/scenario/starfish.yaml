# Catching a starfish with a bowl (tab-scenarios starfish): five arms of two links on a body
# (16 DoF, gravity only, 0.15 kg, 18.4 cm across) dropped from a tilting palm into a bowl
# (inner radius 0.14 m, rim at 55 deg) that a hand holding its rim wobbles.
# Every field, its default and its unit (m, kg, rad, degrees, s): the schema in
# sfx/scenarios/starfish.py (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - starfish_schema
  - _self_
name: starfish
