# Mask strap hooked behind an ear (figure fig-qual top): open band, 6 free points, 18 DoF.
# Geometry (head sphere, D-shaped auricle of capsules, mask edge) is fixed in sfx/scenarios/mask.py.
defaults:
  - mask_schema
  - _self_
name: mask
stiffness: 1.6                 # spring constant k of all seven springs, N/m
rest_lengths: [0.5, 0.05, 0.05, 0.1, 0.1, 0.1, 0.52]   # rest lengths mask top -> mask bottom, m
n_frames: 44                   # frames in all
n_carried: 20                  # of which the first are carried by the fingers (then released)
step: 0.05                     # gradient-flow step away from contact, m/N
max_move: 0.002                # largest move of a point per flow step, m
contact_stiffness: 100.0       # contact penalty stiffness k_c, N/m
skin: 0.035                    # contact skin around obstacles (strap half-thickness), m
settle_steps: 300              # flow steps after each carried frame's finger move
release_steps: 20              # flow steps before the first released frame
release_growth: 1.15           # factor on the steps of each further released frame
goal_centre: [0.6, 0.0, 0.0]   # centre of the goal box of every free point, m
goal_half_width: 0.04          # half width of that box, m
resolution_fraction: 0.25      # motion-check step / thinnest obstacle (0.07 m)
