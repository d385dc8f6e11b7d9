# The 16 points in minutes on 2 cores: 2 trials per point, cheaper physics (1/120 s
# step, 20 solver iterations, pyramid friction, coarser shell) and a COARSER protocol than
# the paper's: levels every 0.06 (not 0.03) with 3 (not 10) configurations each, so that the
# whole physical study (escape energies + trials) fits the reproduce goal (about 4-5 min
# wall on 2 cores). Fewer configurations per level give an object fewer chances to leave
# at each level, so quick's tau_sim sits higher than the protocol's; `paper` keeps the
# protocol (8 trials, 0.03, 10 configurations).
#
# Measured with the paper's levels (0.03, 10 configurations), before this change (all 16 points x 2 trials, 2 joblib workers, on a 2-core machine
# shared with other jobs, load average 4-7): 730 s CPU in all (~6 min on 2 idle cores;
# 24.6 min wall as shared), 9060 s simulated: 12.4 s simulated per CPU s.
# Per trial (CPU s / simulated s): ball 3-7 / 116-254, tape roll 8-16 / 202-387, glue stick
# 2-9 / 62-251, banana 24-61 / 228-556, tori 24-66 / 217-562 (collision detection of the
# banana's hulls and the torus' capsules against the shell's pieces: ~1 ms per step).
# Wall per trial on the shared machine: 7.5-63 s (ball .. tape), 81-316 s (banana, tori).
defaults:
  - default
  - _self_

name: quick
trials: 2
tau_step: 0.06                     # -, the paper: 0.03
configs_per_level: 3               # -, the paper: 10
sim:
  time_step: 0.008333333333333333  # s, 1/120
  solver_iterations: 20            # -; 10 is no faster: collision detection dominates
  cone_friction: false             # pyramid
  n_azimuth: 32                    # -, chords within +-0.21 mm at L's rim (probed <= 0.25 mm)
  profile_tol: 1.0e-04             # m (9 / 11 / 15 sections: 288-480 pieces)
