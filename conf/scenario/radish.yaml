# Radishes held together by a rubber band (tab-scenarios radish): a closed band of 6 points
# (18 DoF, elastic energy, Eq. 2) pushed down a bunch of three radishes towards their tips.
# Every field, its default and its unit (m, N/m, degrees): the schema in sfx/scenarios/radish.py
# (bulbs r 25 mm, taproots 75 mm tapering 6 -> 1.5 mm and splayed 15 deg; band 0.07 m relaxed,
# 40 N/m); override any on the command line, e.g. scenario.<field>=<value>.
defaults:
  - radish_schema
  - _self_
name: radish
