# Elastic band (hair tie) around a conical frustum (wrist): figure fig-quan iv.
# One frame per band size n_b (labels n3..n9); reference 1/2 k n_b (s2 - s1)^2.
defaults:
  - band_schema
  - _self_
name: band
n_points: [3, 4, 5, 6, 7, 8, 9]   # n_b per frame (3 n_b DoF)
base_radius: 0.199    # m, frustum radius at the floor
top_radius: 0.2717    # m, at the top (the wide end the band escapes over)
height: 0.406         # m
rest_radius: 0.21     # m, r1: rest length L = 2 r1 tan(pi / n_b)
stiffness: null       # N/m per spring; null: k = n_b (the paper)
start_height: 0.02    # m, height of the relaxed start polygon
goal_gap: 0.05        # m, goal box starts this far above the top
goal_depth: 0.2       # m, and is this deep (relaxed bands, E = 0)
margin: 0.12          # m, room around the band in the bounds
resolution: 0.005     # m, largest point move between checked states
