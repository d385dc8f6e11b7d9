# Conservative search (Algo. 1): RRT within a shrinking sublevel set.
defaults:
  - conservative_schema
  - _self_
name: conservative
planner: rrt            # rrt | rrtconnect: the feasibility planner of each search
iteration_time_s: 1.0
