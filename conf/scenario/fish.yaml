# A 10-link fish (15 DoF, gravity + torsion springs, Eq. 1) swept into a dustpan-like shovel
# and scooped off a table: figure fig-qual bottom (70 frames). See sfx/scenarios/fish.py.
defaults:
  - fish_schema
  - _self_
name: fish
link_length: 0.03          # m, each of the 10 links (fish 0.30 m long)
link_radius: 0.0125        # m, capsule radius of every link (2.5 cm thick)
link_mass: 0.1             # kg per link
stiffness: 10.0            # N m/rad, torsion spring of every joint
limits: [0.5, 0.4, 0.3, 0.25, 0.25, 0.2, 0.2, 0.15, 0.1]   # rad, +- limit of joints 1..9
table_size: [0.6, 0.6, 0.03]   # m, table top x, y, thickness (upper face at z = 0)
blade_width: 0.36          # m, inside width of the shovel's blade (y)
blade_depth: 0.2           # m, from the back lip to the front edge (x)
blade_thickness: 0.008     # m, the thinnest feature (sets the resolution)
lip_height: 0.09           # m, back lip above the blade
wall_height: 0.09          # m, side walls above the blade
shovel_keys:               # [t s, x m, z m, pitch deg] of the blade's front bottom edge
  - [0.0, -0.06, 0.0, 0.0]     # resting on the table, mouth towards +x
  - [2.0, -0.06, 0.0, 0.0]
  - [2.5, -0.1, 0.1, 0.0]      # lifted level (C)
  - [2.7, -0.1, 0.1, 0.0]
  - [3.5, -0.12, 0.15, -30.0]  # mouth tilted up 30 degrees (D)
  - [3.8, -0.12, 0.15, -30.0]
hand_keys:                 # [t s, x m, z m, pitch deg] of the hand until it grips the handle
  - [0.0, 0.12, 0.0355, 0.0]   # fingers 5 mm above the table, behind the fish
  - [0.15, 0.12, 0.0355, 0.0]
  - [1.45, -0.11, 0.0355, 0.0] # sweeps the fish up the bevel into the shovel (B)
  - [1.6, -0.08, 0.16, 0.0]    # rises
  - [1.8, -0.3, 0.2, 20.0]     # goes over the lip to the handle
grip_time: 2.0             # s, the hand holds the handle from here on
fish_x: 0.06               # m, the fish's line on the table (spine along y)
n_frames: 70               # frames sampled uniformly over the script
sim_dt: 0.001              # s, simulation time step
margin: 0.2                # m, C-space bounds: table footprint +- margin (x, y)
resolution: null           # m, motion-checking step (null: resolution_fraction x blade)
resolution_fraction: 0.25  # of the thinnest feature (8 mm blade: 2 mm)
