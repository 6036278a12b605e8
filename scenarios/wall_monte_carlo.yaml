# Robustness of the paper's Simulation 1 (scenarios/wall.yaml) over random cases: four wall
# stiffnesses × 20 replicates, each with its own error on every entry of P̂(0), disturbance amplitude and onset,
# and sensor noise (docs/sweeps.md). Run with `mrimp sweep`; 80 runs of 10 s.
name: wall_monte_carlo
description: "Monte Carlo over P̂(0) error, disturbance and sensor noise on the paper's wall task"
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
sensor_noise:                  # standard deviations of what the controller measures
  q: 1.0e-5                    # rad (a 17-bit encoder is ≈ 5e-5 rad per count)
  qd: 1.0e-3                   # rad/s
  current: 1.0e-2              # A
  force: 0.5                   # N
  seed: 1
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
  initial_parameter_scales: [1.1, 1.1, 1.1, 1.1, 1.1, 1.1]   # one per adapted parameter (drawn below)
sweep:
  grid:
    - parameter: environment[0].half_space.stiffness
      values: [2.0e4, 6.0e4, 1.0e5, 1.4e5]
  random:
    runs: 20
    seed: 2026
    draws:
      - parameter: controller.initial_parameter_scales   # each P̂_k(0) between 0.8 P_k and 1.4 P_k
        uniform: [0.8, 1.4]
      - parameter: disturbance[0].step.amplitude          # ±50 % of 4 V
        uniform: [0.5, 1.5]
        relative: true
      - parameter: disturbance[1].step.amplitude
        uniform: [0.5, 1.5]
        relative: true
      - parameter: disturbance[0].step.start              # onset 1.5 s ± 0.3 s
        uniform: [1.2, 1.8]
      - parameter: disturbance[1].step.start
        uniform: [1.2, 1.8]
