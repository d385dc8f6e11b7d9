defaults:
  - planner_schema
  - _self_
name: rrt
goal_bias: 0.05
