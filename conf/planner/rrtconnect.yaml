defaults:
  - planner_schema
  - _self_
name: rrtconnect
