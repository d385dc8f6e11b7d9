# Conservative search (Algo. 1): RRT within a shrinking sublevel set.
defaults:
  - conservative_schema
  - _self_
name: conservative
planner: rrt            # rrt | rrtconnect: the feasibility planner of each search
iteration_time_s: 1.0
iterations_per_search: null   # N: each search stops after N planner iterations, not
                              # iteration_time_s (deterministic with budget.iterations)
