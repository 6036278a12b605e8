# three_link: free-space tracking of a 3D reference (impedance never meets a contact)
# Run: cargo run --release -- run robots/three_link.urdf scenarios/three_link_free.yaml
name: three_link_free
description: "three_link: free-space tracking of a 3D reference (impedance never meets a contact)"
duration: 2.00
control_period: 2.0e-4
substeps: 1                  # plant RK4 steps per tick: converged (tests/arms.rs, docs/benchmarks.md)
record_period: 2.0e-3
gravity: [0.0, 0.0, -9.81]
task:
  frame: ee
  axes: [x, y, z]
initial:
  joint_positions: [0, 0.6, -1.2]
trajectory:
  - { cosine_blend: { from: 0.7015, to: 0.6215, start: 0.00, duration: 1.50 } }
  - { cosine_blend: { from: 0.0000, to: 0.1000, start: 0.00, duration: 1.50 } }
  - { cosine_blend: { from: 0.2218, to: 0.2818, start: 0.00, duration: 1.50 } }
tool: point
controller:
  variant: consistent
  impedance:
    mass: [1, 1, 1]
    damping: [100, 100, 100]
    stiffness: [500, 500, 500]
  k1: [50, 50, 50]
  k2: [20, 20, 20]
  gamma: [0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001]
  gamma_eta: 0.01
  sigma: 0.2
  delta: 0.1
  epsilon: 1.0e-3
  gamma_f: 0.2
  sigma_f: 0.55
  initial_parameter_scale: 1.1
  jacobian_damping: 0.01
