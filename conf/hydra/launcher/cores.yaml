# One machine, every core: hydra-joblib-launcher, one process per core (OMPL's bindings
# never release the GIL: processes, not threads).
#   python -m sfx.run -m hydra/launcher=cores seed=0,1,2,3 budget.time_s=10
defaults:
  - joblib
  - _self_
n_jobs: -1
