# panda: pressing on a ball (r = 5 cm, K_e = 2000 N/m), desired 2 cm into it
# Run: cargo run --release -- run robots/panda.urdf scenarios/panda_ball.yaml
name: panda_ball
description: "panda: pressing on a ball (r = 5 cm, K_e = 2000 N/m), desired 2 cm into it"
duration: 2.00
control_period: 2.0e-4
substeps: 1                  # plant RK4 steps per tick: converged (tests/arms.rs, docs/benchmarks.md)
record_period: 2.0e-3
gravity: [0.0, 0.0, -9.81]
task:
  frame: panda_hand_tcp
  axes: [x, y, z]
  orientation: true        # rotation vector of R relative to R(0), world axes (rad)
initial:
  joint_positions: [0, -0.5, 0, -2, 0, 1.6, 0.8]
trajectory:
  - { cosine_blend: { from: 0.4067, to: 0.3767, start: 0.00, duration: 1.00 } }
  - { cosine_blend: { from: 0.0000, to: 0.0000, start: 0.00, duration: 1.00 } }
  - { cosine_blend: { from: 0.5588, to: 0.4688, start: 0.00, duration: 1.00 } }
  - { constant: { value: 0.0000 } }
  - { constant: { value: 0.0000 } }
  - { constant: { value: 0.0000 } }
environment:
  - ball: { center: [0.3767, 0, 0.4388], radius: 0.050, stiffness: 2000.0, damping: 0.0 }
tool: point
controller:
  variant: consistent
  impedance:
    mass: [1, 1, 1, 0.1, 0.1, 0.1]
    damping: [100, 100, 100, 4, 4, 4]
    stiffness: [500, 500, 500, 20, 20, 20]
  k1: [50, 50, 50, 50, 50, 50]
  k2: [20, 20, 20, 5, 5, 5]
  gamma: [0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001, 0.0001]
  gamma_eta: 0.01
  sigma: 0.2
  delta: 0.1
  epsilon: 1.0e-3
  gamma_f: 0.2
  sigma_f: 0.55
  initial_parameter_scale: 1.1
  jacobian_damping: 0.01
  posture: { gain: 2.0 }
