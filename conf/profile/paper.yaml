# The paper's budgets; meant for a cluster (tab-scenarios: hook 300 s x 5 runs, mask and
# shovel 300 s x 12 runs, cube (bowl) 200 s x 10 runs; fig-phys: 8 runs per point;
# appendix: 8 runs of 10 s per gamma; fig-quan iii: a 10-minute runtime at frame B).
defaults: [profile_schema, _self_]
name: paper
time_s: 10.0
seeds: 1
instances: 8   # one 10 s run per instance, as the paper (8 runs per gamma)
fixed_time_s: 10.0
fixed_seeds: 16
hook_time_s: 300.0      # tab-scenarios hook: 300 s, 5 runs
hook_seeds: 5
hook_frame_step: 1
hook_b_time_s: 600.0    # fig-quan iii: 10 minutes
hook_b_seeds: 5
band_time_s: 300.0
band_seeds: 5
qual_time_s: 300.0      # fig-qual: 5-12 runs of 5 minutes per frame
qual_seeds: 12
qual_frame_step: 1
phys_time_s: 200.0      # fig-phys: 8 runs per point
phys_seeds: 8
tori_time_s: 200.0
phys_trials: paper   # the protocol: 8 trials, levels every 0.03, 10 configurations
additional_frame_step: 1
hookfish_time_s: 300.0       # tab-scenarios "hook" (the fish hook of its first figure): 300 s, 5 runs
hookfish_iterations: null
hookfish_seeds: 5
cube_time_s: 200.0           # tab-scenarios cube: 200 s, 10 runs, 5000 samples per batch
cube_iterations: null
cube_seeds: 10
snaplock_time_s: 200.0       # tab-scenarios lock: 200 s, runs "-" (one here), 1000 per batch
snaplock_iterations: null
snaplock_seeds: 1
