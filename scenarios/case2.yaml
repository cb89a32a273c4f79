schema_version: 1
name: case2-disturbed               # default output: results/<name>.h5
description: Paper case 2 - case 1's robot and path with external disturbances and measurement noise.
robot:
  frame: [2.0, 2.0, 4.0]            # m x n x k: the box [0,m]x[0,n]x[0,k], origin at C4
  platform:
    mass: 10.0                      # kg
    size: [0.2, 0.2, 0.2]           # p, q, r (m) -> box inertia of eq. (7)
  # C_i in the world frame, D_i,s in the platform frame (m). Each cable goes to a
  # neighbouring platform corner: the corner-to-corresponding-corner pairing makes
  # W rank 5 at the centre (no yaw moment at all).
  cables:
    - {base: [0.0, 2.0, 0.0], platform: [ 0.1,  0.1, -0.1]}
    - {base: [2.0, 2.0, 0.0], platform: [-0.1, -0.1, -0.1]}
    - {base: [2.0, 0.0, 0.0], platform: [-0.1,  0.1, -0.1]}
    - {base: [0.0, 0.0, 0.0], platform: [ 0.1, -0.1, -0.1]}
    - {base: [0.0, 2.0, 4.0], platform: [ 0.1, -0.1,  0.1]}
    - {base: [2.0, 2.0, 4.0], platform: [-0.1,  0.1,  0.1]}
    - {base: [2.0, 0.0, 4.0], platform: [-0.1, -0.1,  0.1]}
    - {base: [0.0, 0.0, 4.0], platform: [ 0.1,  0.1,  0.1]}
  tension: {min: 0.0, max: 200.0}   # N; a scalar or one value per cable
gravity: [0.0, 0.0, -9.8]           # m/s^2
initial:
  pose: [1.0, 1.0, 0.5, 0.0, 0.0, 0.0]   # x y z (m), phi_x phi_y phi_z (rad); velocity = 0
trajectory:                         # starts at initial.pose; each segment is rest-to-rest
  - {type: line, to: [1.0, 1.0, 2.0], duration: 4.0}       # position only, orientation held
  - {type: line, to: [1.5, 1.0, 2.0], duration: 2.0}
  - {type: circle, center: [1.0, 1.0, 2.0], radius: 0.5, turns: 1, duration: 10.0}
  - {type: line, to: [1.0, 1.0, 2.0], duration: 2.0}
  - {type: hold, duration: 2.0}
controller:
  type: smc
  C: [4, 4, 4, 3, 3, 3]             # sliding surface gains, eq. (10)
  alpha: [8, 8, 8, 5, 5, 5]         # switching gains, eq. (11)
  switching: sat                    # sign | sat (eq. 15)
  boundary_layer: 0.05              # Delta of eq. (15)
allocator:
  method: bvls                      # bvls | nullspace | pinv | qp (+ method options)
simulation:
  dt: 0.001                         # control period, s; duration = the trajectory's length
  integrator: rk4
  substeps: 1                       # plant RK4 steps per control period
  model: paper                      # plant dynamics of eq. (2)/(7)
# Amplitudes (our reconstruction; the paper gives none) are chosen so that the run is clearly
# disturbed, tracking errors ~100x case 1's (~3e-4 m, ~5e-4 rad RMSE, the paper's order), while
# the tensions BVLS needs stay well inside [0, 200] N (max ~60 N): 2 N is 2 % of the weight.
disturbances:                       # external wrench [F; M] (N, N m), world frame, summed; start/stop in s
  - {type: sine, amplitude: [2, 2, 2, 0.02, 0.02, 0.02], frequency: 0.5, phase: 0.0}
  - {type: step, at: 8.0, value: [3, 0, 0, 0, 0, 0]}
  - {type: constant, value: [0, 1, 0, 0, 0, 0], start: 12.0, stop: 14.0}
  - {type: random, std: [1, 1, 1, 0.01, 0.01, 0.01]}   # Gaussian, redrawn every control period, seeded
noise:                              # added to what the controller measures, Gaussian, seeded
  pose_std: [1.0e-5, 1.0e-5, 1.0e-5, 1.0e-5, 1.0e-5, 1.0e-5]         # m, rad
  velocity_std: [1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]     # m/s, rad/s
seed: 0
