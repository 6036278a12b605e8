# three_link: pressing on a ball (r = 5 cm, K_e = 2000 N/m), desired 2 cm into it
# Run: cargo run --release -- run robots/three_link.urdf scenarios/three_link_ball.yaml
name: three_link_ball
description: "three_link: pressing on a ball (r = 5 cm, K_e = 2000 N/m), desired 2 cm into it"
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
  - { cosine_blend: { from: 0.7015, to: 0.6715, start: 0.00, duration: 1.00 } }
  - { cosine_blend: { from: 0.0000, to: 0.0000, start: 0.00, duration: 1.00 } }
  - { cosine_blend: { from: 0.2218, to: 0.1318, start: 0.00, duration: 1.00 } }
environment:
  - ball: { center: [0.6715, 0, 0.1018], radius: 0.050, stiffness: 2000.0, damping: 0.0 }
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
