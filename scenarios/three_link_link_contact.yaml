# three_link: the tool presses on a ball while the upper arm swings onto a second ball (link contact)
# Run: cargo run --release -- run robots/three_link.urdf scenarios/three_link_link_contact.yaml
name: three_link_link_contact
description: "three_link: tool pressing on a ball (K_e = 2000 N/m) while the upper arm swings onto an obstacle ball near the elbow (link contact, K_e = 5000 N/m)"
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
  - { cosine_blend: { from: 0.7015, to: 0.5500, start: 0.00, duration: 1.00 } }
  - { cosine_blend: { from: 0.0000, to: 0.0000, start: 0.00, duration: 1.00 } }
  - { cosine_blend: { from: 0.2218, to: 0.1500, start: 0.00, duration: 1.00 } }
environment:
  # what the tool presses on: top at z = 0.17 m, desired 2 cm into it
  - ball: { center: [0.55, 0, 0.12], radius: 0.050, stiffness: 2000.0, damping: 0.0 }
  # the obstacle the upper arm (link contact) swings onto as the elbow goes down and in
  - ball: { center: [0.145, 0, -0.077], radius: 0.040, stiffness: 5000.0, damping: 20.0 }
tool: point
# every link with <collision> primitives except the tool's (forearm) and the base: turret, upper_arm
link_contacts: all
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
