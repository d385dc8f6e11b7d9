# Tori with a sector cut away, resting in bowl S (fig-phys iii); e / (m g) in dm.
# Geometry: sfx/scenarios/tori.py (bowls from sfx/scenarios/bowl.py). Lengths m, masses kg.
defaults:
  - tori_schema
  - _self_
name: tori
bowls: [S, M, L]                   # bowl names
rim_heights: [0.038, 0.053, 0.069] # m, flange face to the rim's crest, one per bowl
rim_radii: [0.076, 0.082, 0.087]   # m, radius of the rim ring's centre circle
wall_radius: 0.005                 # m, tube radius of the wall's capsule rings (wall 1 cm)
floor_thickness: 0.008             # m, floor disc: inner floor this high above the flange
floor_radius: 0.025                # m, floor disc radius (the wall starts tangent there)
ring_spacing: 0.006                # m, largest ring spacing along the profile (< 2 wall_radius)
max_sag: 0.001                     # m, largest chord sag of a ring
flange_radius: 0.0315              # m, robot flange under the bowl
flange_thickness: 0.011            # m
arm_radius: 0.04                   # m, arm link under the flange
arm_length: 0.05                   # m
g: 9.81                            # m/s^2
time_step: 0.004166666666666667    # s, simulation step (1/240)
max_sim_time: 10.0                 # s, simulation stops at rest or after this
friction: 0.5                      # -, object's Coulomb coefficient (bowl's is 1)
rolling_friction: 0.0001           # m, rolling and spinning friction of the object
damping: 0.1                       # -, pybullet linear and angular damping
drop_gap: 0.01                     # m, object's lowest point above the floor at release
drop_tilt_deg: 10.0                # deg, tilt of the release pose (seeded axis)
clearance: 1.0e-05                 # m, gap left after lifting a penetrating frame free
seed: 0                            # -, draws each frame's tilt axis and heading
bounds_margin: 0.02                # m, C-space bounds beyond the obstacles + object radius
goal_depth: 0.02                   # m, height of the goal box below every obstacle
resolution: null                   # m, motion-checking step (null: feature / 4)
bowl: S                            # the bowl the tori rest in (one of bowls)
cuts_deg: [45.0, 60.0, 90.0, 120.0] # deg, sector cut away (one frame each, labels cut45 ...)
torus_radius: 0.042                # m, centre-circle radius (outer diameter 10.5 cm)
tube_radius: 0.0105                # m (2.1 cm thick)
mass_45: 0.038                     # kg at a 45 deg cut; mass is proportional to the arc left
n_segments: 14                     # -, capsules along the remaining arc (<= 14)
