schema_version: 1
name: case1-nominal                 # default output: results/<name>.h5
description: Paper case 1 - vertical ascent, circle R = 0.5 m, return; no disturbances.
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
seed: 0
