# submitit on this machine (hydra-submitit-launcher's submitit_local): every run a
# subprocess started as SLURM would start it. Tests the cluster path without a cluster:
#   python -m sfx.run -m hydra/launcher=local seed=0,1 budget.iterations=20000
defaults:
  - submitit_local
  - _self_
timeout_min: ${sfx.timeout_min:${budget.time_s}}   # the run's budget + 25 % + 5 min
cpus_per_task: 1
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
