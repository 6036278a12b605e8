# ur5: pressing on a plane tilted 20 deg about y; K_e = 2000 N/m, desired 2 cm into it
# Run: cargo run --release -- run robots/ur5.urdf scenarios/ur5_tilted_plane.yaml
name: ur5_tilted_plane
description: "ur5: pressing on a plane tilted 20 deg about y; K_e = 2000 N/m, desired 2 cm into it"
duration: 2.00
control_period: 2.0e-4
substeps: 1                  # plant RK4 steps per tick: converged (tests/arms.rs, docs/benchmarks.md)
record_period: 2.0e-3
gravity: [0.0, 0.0, -9.81]
task:
  frame: tool0
  axes: [x, y, z]
  orientation: true        # rotation vector of R relative to R(0), world axes (rad)
initial:
  joint_positions: [0, -1.2, 1.6, -1.97, -1.5708, 0]
trajectory:
  - { cosine_blend: { from: 0.6099, to: 0.5860, start: 0.00, duration: 1.00 } }
  - { cosine_blend: { from: 0.1091, to: 0.1091, start: 0.00, duration: 1.00 } }
  - { cosine_blend: { from: 0.2502, to: 0.1844, start: 0.00, duration: 1.00 } }
  - { constant: { value: 0.0000 } }
  - { constant: { value: 0.0000 } }
  - { constant: { value: 0.0000 } }
environment:
  - half_space: { point: [0.592799, 0.1091, 0.203215], normal: [0.342020, 0.0, 0.939693], stiffness: 2000.0, damping: 0.0 }
tool: point
controller:
  variant: consistent
  impedance:
    mass: [1, 1, 1, 0.1, 0.1, 0.1]
    damping: [100, 100, 100, 4, 4, 4]
    stiffness: [500, 500, 500, 20, 20, 20]
  k1: [50, 50, 50, 50, 50, 50]
  k2: [20, 20, 20, 5, 5, 5]
  gamma: [0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001]
  gamma_eta: 0.01
  sigma: 0.2
  delta: 0.1
  epsilon: 1.0e-3
  gamma_f: 0.2
  sigma_f: 0.55
  initial_parameter_scale: 1.1
  jacobian_damping: 0.01
