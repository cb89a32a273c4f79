schema_version: 1
name: cogiro
description: CoGiRo (LIRMM / Tecnalia), suspended 8-cable robot, as modelled in CASPR; short lift and hold.
# Source: CASPR (github.com/darwinlau/CASPR), data/model_config/models/SCDM/
#   spatial_manipulators/CoGiRo/CoGiRo_bodies.xml and CoGiRo_cables.xml (cable set
#   `original`), shipped in scenarios/robots/caspr/CoGiRo/.
# Our model takes moments about the platform origin, so the origin here is CASPR's
# centre of mass: every platform point is CASPR's minus the CoM (-0.034, -0.013, 0.264),
# and CASPR's home q = (0, 0, 2, 0, 0, 0) becomes (-0.034, -0.013, 2.264, 0, 0, 0).
robot:
  frame: {min: [-7.4594, -5.5342, 0.0], max: [7.5208, 5.4753, 5.42]}   # anchors' bounding box, z from 0
  platform:
    mass: 91.058                    # kg
    # Inertia about the CoM, diagonal only: CASPR also lists Ixy -0.453, Ixz 3.012,
    # Iyz -1.539 (< 10 % of the diagonal); they are dropped because CASPR's sign
    # convention for them is not stated. The static workspace does not depend on it.
    inertia: [36.598, 35.982, 25.439]
  cables:                           # base: CASPR anchor (world); platform: CASPR point - CoM
    - {base: [-7.1775, -5.4361, 5.3911], platform: [ 0.5372, -0.4798, -0.2640]}
    - {base: [-7.4594, -5.1504, 5.3999], platform: [-0.4757,  0.3638,  0.7336]}
    - {base: [-7.3911,  5.1940, 5.3976], platform: [-0.4692, -0.2570, -0.2640]}
    - {base: [-7.1026,  5.4753, 5.4094], platform: [ 0.5300,  0.3691,  0.7356]}
    - {base: [ 7.2398,  5.3759, 5.4093], platform: [-0.4692,  0.5058, -0.2640]}
    - {base: [ 7.5208,  5.0851, 5.4200], platform: [ 0.5338, -0.3274,  0.7351]}
    - {base: [ 7.4461, -5.2539, 5.3874], platform: [ 0.5361,  0.2880, -0.2647]}
    - {base: [ 7.1608, -5.5342, 5.3973], platform: [-0.4705, -0.3333,  0.7336]}
  tension: {min: 100.0, max: 5000.0}   # N, CASPR f_min / f_max (all cables)
gravity: [0.0, 0.0, -9.8]           # m/s^2
initial:
  pose: [-0.034, -0.013, 2.264, 0.0, 0.0, 0.0]   # CASPR home (0, 0, 2) shifted to the CoM
trajectory:
  - {type: line, to: [-0.034, -0.013, 2.764], duration: 4.0}   # lift 0.5 m
  - {type: hold, duration: 1.0}
controller:
  type: smc
  C: [4, 4, 4, 3, 3, 3]             # sliding surface gains, eq. (10)
  alpha: [8, 8, 8, 5, 5, 5]         # switching gains, eq. (11)
  switching: sat
  boundary_layer: 0.05
allocator:
  method: bvls
simulation:
  dt: 0.001                         # s
  integrator: rk4
  substeps: 1
  model: paper
workspace:
  resolution: 0.2                   # m: 75 x 56 x 28 cells over the 15 x 11 x 5.4 m frame
seed: 0
