# Simulated perturbation trials (paper appendix, "Details of Real World Experiments") on
# pybullet's Franka Panda: sfx.bowls.perturbation. Schema: PerturbationConfig (every field
# validated; a bad value names the field). Units: rad, rad/s, rad/s^2, s, m, kg, N.
# This file holds every assumption; quick / smoke / paper change only what they say.
defaults:
  - perturbation_schema
  - _self_

name: default
trials: 8                    # -, trials per object and bowl (the paper's 8)
seed: 0                      # -, trial k draws from numpy.random.default_rng([seed, k])

# protocol (paper appendix)
beta_init: [0.0, -0.7853981633974483, 0.0, -2.356194490192345, 0.0, 1.5707963267948966, 0.7853981633974483]
                             # rad, [0, -pi/4, 0, -3pi/4, 0, pi/2, pi/4]: the bowl is level here
perturbed_joints: [2, 3, 5, 6, 7]   # 1-based; joints 1 and 4 stay at beta_init
configs_per_level: 10        # -, configurations per level
tau_step: 0.03               # -, level increment (levels 0, 0.03, 0.06, ...)
tau_max: 1.5                 # -, last level; still in after it: censored. Joint 2 reaches its
                             #    URDF limit (-1.8326 rad) above tau = 1.33: draws are clipped

# motion: straight lines in joint space, synchronised trapezoidal profile, position motors.
# Not given in the paper: 0.3 x the Panda's rated joint speeds (panda.urdf: 2.175 rad/s
# joints 1-4, 2.61 rad/s joints 5-7) and accelerations (Franka datasheet 15, 7.5, 10, 12.5,
# 15, 20, 20 rad/s^2), like a motion planner's velocity / acceleration scaling of 0.3.
joint_speed_limit: [0.6525, 0.6525, 0.6525, 0.6525, 0.783, 0.783, 0.783]   # rad/s
joint_accel_limit: [4.5, 2.25, 3.0, 3.75, 4.5, 6.0, 6.0]                   # rad/s^2
dwell_s: 0.3                 # s, hold at each configuration after reaching it
settle_s: 1.0                # s, the object settles at beta_init before level 0
position_gain: 0.2           # -, pybullet position-motor gain (measured joint tracking error
                             #    <= 3.3 mrad at 1/240 s, <= 6.5 mrad at 1/120 s)
velocity_gain: 1.0           # -, pybullet position-motor velocity gain
finger_opening: 0.03         # m, per finger: the handle's top blocks are 60 mm wide
escape_radius: null          # m, escape when the centre of mass leaves r <= this (or z < 0) in
                             #    the bowl frame; null: the shell's widest outer radius
                             #    (0.0750 / 0.0813 / 0.0864 m for S / M / L)

sim:
  time_step: 0.004166666666666667  # s, 1/240 (pybullet's default)
  solver_iterations: 50            # -, pybullet's default
  cone_friction: true              # Coulomb cone (pybullet's default); false: pyramid
  gravity: 9.81                    # m/s^2
  friction: 0.5                    # -, Coulomb coefficient of the object's contacts (PLA on
                                   #    PLA, felt on PLA: 0.3-0.6; assumed)
  rolling_friction: 0.0005         # m, rolling resistance arm (assumed)
  spinning_friction: 0.0005        # m, spinning resistance arm (assumed)
  restitution: 0.0                 # -, light objects in a hand-held printed bowl (assumed)
  linear_damping: 0.0              # 1/s
  angular_damping: 0.0             # 1/s
  n_azimuth: 48                    # -, shell sectors: chords within +-0.09 mm at L's rim
  profile_tol: 5.0e-05             # m, merged profile segments fill the inner chords by <= this
                                   #    (15 / 17 / 21 sections for S / M / L: 720-1008 pieces)
  bowl_density: 1240.0             # kg/m^3, PLA (the bowl's mass in the URDF; the simulation
                                   #    drives the bowl by the hand)
  settle_speed: 0.001              # m/s   } the object rests when under both
  settle_spin: 0.02                # rad/s } for settle_hold_s
  settle_hold_s: 0.5               # s
  settle_max_s: 10.0               # s, cap of sfx.bowls.dynamics.settle
  lift_max: 0.005                  # m, a penetrating start pose is freed by at most this
  clearance: 1.0e-05               # m, gap left after freeing it
