# Seconds: used by the tests (every notebook in a few seconds of planning).
defaults: [profile_schema, _self_]
name: smoke
time_s: 3.0
seeds: 1
instances: 2
fixed_time_s: 2.0
fixed_seeds: 2
hook_time_s: 1.0        # s per run; frames 0, 13 (B), 26
hook_seeds: 1
hook_frame_step: 13
hook_b_time_s: 1.0      # s per run, frame B, 7 configurations
hook_b_seeds: 1
band_time_s: 1.0        # s per run, 7 frames x 2 configurations
band_seeds: 1
qual_time_s: 1.0        # s per run; every 22nd frame and A-D (mask 5, fish 7 frames)
qual_seeds: 1
qual_frame_step: 22
phys_time_s: 30.0       # s, safety net; 12 object/bowl frames
phys_seeds: 1
tori_time_s: 30.0       # s, safety net; 4 tori
phys_iterations: {bitstar: 50}   # the seed's certificate and a few refinement steps
tori_iterations: {bitstar: 50}
phys_perturbation: smoke
