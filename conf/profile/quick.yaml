# Default of `nox -s reproduce`: every figure on a 2-core machine in <= 30 min wall.
# Budget plan, from an empty result store: wall = runs x (budget + overhead) / 2 cores.
# Overhead per run (measured): ~1 s (scene, dense certification); ~3 s more for seeded
# runs (the certified seed path is computed outside budget.time_s; the fish's certification
# is slow too).
#   gamma + fixed_instance (existing)                                         ~ 7 min
#   hook frames: 27 frames x 3 estimators x 1 run x 4 s     = 81 runs x 5 s  ~ 3.4 min
#   hook frame B: 7 configurations x 3 runs x 15 s          = 21 runs x 16 s ~ 2.8 min
#   band: 7 n_b x 2 configurations x 1 run x 15 s           = 14 runs x 17 s ~ 2.0 min
#   mask + fish: (13 + 20 frames: every 4th, A-D) x 2 runs x 3 s = 66 x 6.5 s ~ 3.6 min
#   bowls and tori: 16 x 3 runs x 500 BIT* iterations + 16 x 2 perturbation trials ~ 5 min
#   notebook and worker start-up, references, key-frame pictures              ~ 2 min
#   total                                                                    ~ 25 min
defaults: [profile_schema, _self_]
name: quick
time_s: 5.0
seeds: 2
instances: 4
fixed_time_s: 10.0
fixed_seeds: 8
hook_time_s: 4.0
hook_seeds: 1
hook_frame_step: 1
hook_b_time_s: 15.0
hook_b_seeds: 3
band_time_s: 15.0
band_seeds: 1
qual_time_s: 3.0
qual_seeds: 2
qual_frame_step: 4
phys_time_s: 60.0       # s, safety net; fig-phys ii: 12 points x 3 seeds
phys_seeds: 3
phys_iterations: {bitstar: 500}       # BIT* + seed + refine: ~1-6 s per run
tori_time_s: 60.0       # s, safety net; fig-phys iii: 4 tori x 3 seeds
tori_iterations: {bitstar: 500}
phys_perturbation: quick              # conf/perturbation/quick.yaml: 2 trials per point
