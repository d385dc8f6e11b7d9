# One escape-energy run. Compose with: python -m sfx.run scenario=ellipses estimator=optimal ...
defaults:
  - config_schema
  - scenario: ellipses
  - estimator: optimal
  - planner: bitstar
  - profile: quick
  - optional tuned: ${scenario}_${estimator}
  - optional tuned_planner: ${scenario}_${planner}
  - override hydra/launcher: cores
  - _self_

seed: 0
frame: 0
store: results   # result store, relative to the directory the command runs in
force: false     # true: recompute even if the store holds this config

budget:
  time_s: 10.0
  iterations: null
  trace_interval_s: 0.05

hydra:
  job_logging:          # log lines (progress of a run, warnings) on stderr: stdout keeps
    handlers:           # the one summary line per run
      console:
        stream: ext://sys.stderr
  run:
    dir: outputs/${scenario.name}/${estimator.name}/${now:%Y-%m-%d_%H-%M-%S}
  sweep:
    dir: multirun/${now:%Y-%m-%d_%H-%M-%S}-${sfx.unique:}   # unique: two sweeps in one second
    subdir: ${hydra.job.override_dirname}
  callbacks:
    sweep_summary:            # summaries of submitit tasks on the submitting console
      _target_: sfx.run.SweepSummary
  job:
    chdir: false
    config:
      override_dirname:
        exclude_keys: [store, force]
