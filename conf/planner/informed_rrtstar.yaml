defaults:
  - planner_schema
  - _self_
name: informed_rrtstar
