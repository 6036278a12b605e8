# Simulation 2 of the paper: scenarios/wall.yaml against four wall stiffnesses
# K_e = 2e4, 6e4, 1e5, 1.4e5 N/m (Figs. 12–13). Everything else is Simulation 1.
name: stiffness_sweep
description: "Paper Simulation 2: the wall scenario for four environment stiffnesses"
duration: 10.0
control_period: 1.0e-4
substeps: 1
record_period: 1.0e-3
gravity: [0.0, -9.81, 0.0]
task:
  frame: ee
  axes: [x, y]
initial:
  tool_position: [-0.059, 1.259]
  ik_seed: [0.5, 1.5]
trajectory:
  - cosine_blend: { from: 0.0, to: 1.3, start: 0.0, duration: 3.0 }
  - constant: { value: 1.3 }
environment:
  - half_space: { point: [1.29, 0.0, 0.0], normal: [-1.0, 0.0, 0.0], stiffness: 1.0e5, damping: 0.0 }
tool: point
disturbance:
  - step: { amplitude: 4.0, start: 1.5 }
  - step: { amplitude: 4.0, start: 1.5 }
controller:
  variant: paper
  impedance:
    mass: [5.4, 5.4]
    damping: [1500.0, 1500.0]
    stiffness: [500.0, 500.0]
  k1: [125.0, 125.0]
  k2: [2.8, 4.0]
  gamma: [0.01, 0.01, 0.01, 0.01, 0.01, 0.1]
  gamma_eta: 0.1
  sigma: 0.2
  delta: 0.1
  epsilon: 1.0e-3
  gamma_f: 0.8
  sigma_f: 0.55
  initial_parameter_scale: 1.1
sweep:
  parameter: environment[0].half_space.stiffness
  values: [2.0e4, 6.0e4, 1.0e5, 1.4e5]
