# Default of `nox -s reproduce`. The studies of gamma, the fixed instance and the hook run
# on iteration budgets (`<p>iterations`, sfx.studies.budgets): the same commit gives the
# same tables on any machine of this kind and under any load; `<p>time_s` is then only the
# safety net (generous: it must never bind). Iteration counts are sized from rates
# measured on the 2-core machine (idle): BIT* ~30k iterations/s on the ellipses, ~800/s
# on the hook; RRT* ~2.5k/s (ellipses), ~250/s (hook: 12000 iterations took 44-51 s at
# frame B, the reason for 3000 there); the RRT of the conservative and
# binary searches ~50k/s (ellipses), ~8k/s (hook).
# Budget plan, from an empty result store: wall = runs x (budget + overhead) / 2 cores.
# Overhead per run (measured): ~1 s (scene, dense certification); ~3 s more for seeded
# runs (the certified seed path is computed outside budget.time_s; the fish's certification
# is slow too).
# Measured (`python -m sfx.reproduce`, empty store, 2 idle cores, commit 4f3bcab):
#   fixed_instance   41 runs                                         47 s
#   gamma            85 runs                                         85 s
#   hook            102 runs (27 frames x 3 estimators; frame B 7 x 3)  2 min 22 s
#   band             14 runs (7 BIT*, 7 roadmap of 1 000 000 samples) 65 s
#   qualitative     140 runs (mask + fish, every 4th frame and A-D, 2 configurations)  2 min 02 s
#   physical         60 runs + 16 trial sets (2 trials each)      4 min 13 s
#   additional      124 runs                                         57 s
#   additional_deformable 48 runs                                    29 s
#   scenarios_table                                                   5 s
#   total (with notebook start-up and the index)                 13 min 29 s
# On a loaded machine (load ~2.5) the same took 18 min with the older hook budget; the
# tables are the same (iteration budgets), only the wall-clock columns differ.
defaults: [profile_schema, _self_]
name: quick
time_s: 60.0            # safety net; gamma: 9 gammas x 4 instances x 2 seeds BIT* runs
seeds: 2
instances: 4
iterations: {bitstar: 60000}          # ~2 s per run
fixed_time_s: 60.0      # safety net; 5 estimators x 8 seeds
fixed_seeds: 8
fixed_iterations: {bitstar: 60000, rrtstar: 6000, informed_rrtstar: 6000,
                   conservative: 100000, binary: 100000}    # ~2-3 s per run
fixed_iterations_per_search: 10000
hook_time_s: 60.0       # safety net; 27 frames x 3 estimators x 1 run
hook_seeds: 1
hook_frame_step: 1
hook_iterations: {bitstar: 1500, conservative: 8000, binary: 8000}   # ~2 s per run
hook_iterations_per_search: 2000
hook_b_time_s: 120.0    # safety net; frame B: 7 configurations x 3 runs
hook_b_seeds: 3
hook_b_iterations: {bitstar: 5000, rrtstar: 3000, informed_rrtstar: 3000,
                    sorrtstar: 3000, conservative: 30000, binary: 30000}  # ~4-12 s per run
hook_b_iterations_per_search: 3000
band_time_s: 300.0      # safety net (s; the roadmap runs take 3-30 s); band: 7 n_b x 2 configurations x 1 run
band_seeds: 1
band_iterations: 200    # plain BIT*: planner iterations per run
band_roadmap_samples: 1000000   # sfx's configuration (roadmap + seed): samples per run (3-30 s)
qual_time_s: 30.0       # safety net (s); mask + fish: every 4th frame and A-D, 2 runs
qual_seeds: 2
qual_frame_step: 4
qual_iterations: 120    # BIT* + seed + refine per run: mask ~1 s (~140 iterations/s), fish ~5 s (~24/s)
qual_roadmap_samples: {mask: 300000, fish: 40000}   # sfx's configuration (roadmap + seed): ~5 s per run
phys_time_s: 120.0      # s, safety net (must not bind, also on a loaded machine); 12 points x 3 seeds
phys_seeds: 3
phys_iterations: {bitstar: 200}       # BIT* + refinement proposals (half each), after the seed
tori_time_s: 120.0      # s, safety net; fig-phys iii: 4 tori x 3 seeds
tori_iterations: {bitstar: 200}
tori_plain_iterations: 600    # plain BIT* (the paper's method) on the tori, fig-phys iii
phys_trials: quick              # conf/perturbation/quick.yaml: 2 trials per point
additional_frame_step: 1     # fig-additional-scenarios: every frame, 2 runs each
hookfish_time_s: 60.0        # safety net (s); the budget is the iteration count
hookfish_iterations: 600
hookfish_seeds: 2
cube_time_s: 60.0
cube_iterations: 300         # the 12 proved cages spend it all and find nothing
cube_seeds: 2
snaplock_time_s: 60.0
snaplock_iterations: 2000    # 90 % refinement (sfx's default for the snap lock)
snaplock_seeds: 2
