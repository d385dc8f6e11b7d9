# A rope loop carrying two blood bags, grasped by a three-fingered gripper (tab-scenarios rope):
# six points joined by inextensible 0.1 m segments (18 DoF), gravity of 10 g of rope per point and
# two 0.45 kg bags (E = sum m g z); the wrist turns the palm up while the fingers close.
# Every field, its default and its unit (m, kg, N/m, degrees): the schema in sfx/scenarios/rope.py
# (override any on the command line, e.g. scenario.<field>=<value>).
defaults:
  - rope_schema
  - _self_
name: rope
