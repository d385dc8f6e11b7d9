# Seconds: used by the tests (every notebook in a few seconds of planning).
defaults: [profile_schema, _self_]
name: smoke
time_s: 30.0            # safety net of the iteration budgets below
seeds: 1
instances: 2
iterations: {bitstar: 20000}
fixed_time_s: 30.0
fixed_seeds: 2
fixed_iterations: {bitstar: 20000, rrtstar: 2000, informed_rrtstar: 2000,
                   conservative: 30000, binary: 30000}
fixed_iterations_per_search: 5000
hook_time_s: 30.0       # frames 0, 13 (B), 26
hook_seeds: 1
hook_frame_step: 13
hook_iterations: {bitstar: 1000, conservative: 3000, binary: 3000}
hook_iterations_per_search: 1000
hook_b_time_s: 30.0     # frame B, 7 configurations
hook_b_seeds: 1
hook_b_iterations: {bitstar: 1000, rrtstar: 1000, informed_rrtstar: 1000, sorrtstar: 1000,
                    conservative: 3000, binary: 3000}
hook_b_iterations_per_search: 1000
band_time_s: 20.0       # safety net (s); 7 frames x 2 configurations
band_seeds: 1
band_iterations: 15     # plain BIT*: planner iterations per run (~1 s)
band_roadmap_samples: 2000   # sfx's configuration (roadmap + seed), samples per run
qual_time_s: 20.0       # safety net (s); every 22nd frame and A-D (mask 5, fish 7 frames)
qual_iterations: 10     # BIT* + seed + refine per run (~0.1-0.5 s)
qual_roadmap_samples: {mask: 2000, fish: 1000}   # sfx's configuration (roadmap + seed)
qual_seeds: 1
qual_frame_step: 22
phys_time_s: 30.0       # s, safety net; 12 object/bowl frames
phys_seeds: 1
tori_time_s: 30.0       # s, safety net; 4 tori
phys_iterations: {bitstar: 50}   # the seed's certificate and a few refinement steps
tori_iterations: {bitstar: 50}
tori_plain_iterations: 100
phys_trials: smoke
additional_frame_step: 6     # fig-additional-scenarios: every 6th frame and A-D
hookfish_time_s: 20.0
hookfish_iterations: 40
hookfish_seeds: 1
cube_time_s: 20.0
cube_iterations: 30
cube_seeds: 1
snaplock_time_s: 20.0
snaplock_iterations: 100
snaplock_seeds: 1
