# Rigid ring (torus of 24 capsules, 6 DoF, m g = 1: E = z) dropped onto a J hook:
# figure fig-quan i-1, ii (27 frames), iii (frame B). See sfx/scenarios/hook.py.
defaults:
  - hook_schema
  - _self_
name: hook
ring_outer_radius: 0.112   # m, torus outer radius
tube_radius: 0.0155        # m, torus tube radius
n_segments: 24             # capsules of the ring (a 24-gon swept by the tube)
wire_radius: 0.006         # m, hook wire radius
bend_radius: 0.04          # m, centre-line radius of the half-circle bend
bend_segments: 16          # capsules of the bend
shank_length: 0.15         # m, shank from the bend centre up to the plate
tip_height: 0.06           # m, tip end above the bend centre
plate_x: 0.17              # m, base plate size along x
plate_y: 0.25              # m, along y
plate_thickness: 0.01      # m
mass: 1.0                  # kg
g: 1.0                     # m/s^2 of the energy (m g = 1)
sim_gravity: 9.81          # m/s^2 of the pybullet simulation
time_step: 0.001           # s, fixed simulation step
friction: 0.5              # Coulomb friction coefficient (ring and hook)
drop_offset: -0.04         # m, y of the ring centre at release
drop_height: 0.05          # m, ring's upper arc above the bend's lowest point at release
n_frames: 27               # frames sampled from the simulation
frame_interval: 0.05       # s between frames
clearance: 1.0e-5          # m, gap left when a penetrating frame is lifted free
resolution: null           # m, motion-checking step (null: a quarter of the thinnest part)
bounds_margin: 0.03        # m, C-space box: ring radius + this beyond the hook wire
goal_depth: 0.03           # m, height of the goal box below the hook
path_margin: 2.0e-5        # m, reference path height above the critical pose
