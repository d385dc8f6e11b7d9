# SLURM: one array job per run (hydra-submitit-launcher's submitit_slurm); see
# docs/cluster.md. Partition, account and QoS come from the environment:
#   SFX_PARTITION=cpu python -m sfx.run -m hydra/launcher=slurm scenario=hook \
#       frame='range(27)' seed=0,1,2,3,4 budget.time_s=300 store=/shared/sfx-results
# Each run uses one core (OMPL planners are single-threaded). The store must be on a
# filesystem every node sees; a relative store= is resolved against the submitting
# directory. A swept budget.time_s: sfx.run sets timeout_min from the largest; more
# than 1000 runs: consecutive arrays of 1000 (SFX_ARRAY_LIMIT). See docs/cluster.md.
defaults:
  - submitit_slurm
  - _self_
partition: ${oc.env:SFX_PARTITION,null}
account: ${oc.env:SFX_ACCOUNT,null}
qos: ${oc.env:SFX_QOS,null}
timeout_min: ${sfx.timeout_min:${budget.time_s}}   # the run's budget + 25 % + 5 min
cpus_per_task: 1
mem_gb: 4
array_parallelism: ${oc.decode:${oc.env:SFX_ARRAY_PARALLELISM,128}}   # runs at once
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
setup:                             # before each run: one thread per library (one core)
  - export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
