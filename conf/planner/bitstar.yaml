defaults:
  - planner_schema
  - _self_
name: bitstar
samples_per_batch: 1000   # tuned on the 2D benchmark (the paper's appendix used 2000)
rewire_factor: 0.5        # as in the paper's appendix
