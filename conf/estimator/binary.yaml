# Binary search (Algo. 2); its e- is a probabilistic lower bound.
defaults:
  - binary_schema
  - _self_
name: binary
planner: rrt            # rrt | rrtconnect: the feasibility planner of each search
iteration_time_s: 1.0
iterations_per_search: null   # N: each search stops after N planner iterations, not
                              # iteration_time_s (deterministic with budget.iterations)
e_eps: null
e_max: null
