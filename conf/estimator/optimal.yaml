# Energy-biased optimal search (Eq. 6); gamma > 0: hybrid cost c_e + gamma c_l (appendix).
defaults:
  - optimal_schema
  - _self_
name: optimal
gamma: 0.0
refine: 0.0   # fraction of the budget lowering the found path's bottleneck (0: planner only)
seed_path: false   # true: start from the best certified lift / stretch-and-lift seed path
