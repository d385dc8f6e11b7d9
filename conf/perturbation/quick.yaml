# The 16 points in a few minutes on 2 cores: 2 trials per point and cheaper physics
# (1/120 s step, 20 solver iterations, pyramid friction, coarser shell). Same protocol.
# Measured per trial (see the report; CPU s, simulated s, CPU ratio): filled in below.
defaults:
  - default
  - _self_

name: quick
trials: 2
sim:
  time_step: 0.008333333333333333  # s, 1/120
  solver_iterations: 20            # -
  cone_friction: false             # pyramid
  n_azimuth: 32                    # -, chords within +-0.21 mm at L's rim
  profile_tol: 1.0e-04             # m (9 / 11 / 15 sections: 288-480 pieces)
