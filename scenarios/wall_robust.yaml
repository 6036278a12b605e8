# The wall task of Simulation 1 (Section 6) run for 60 s with `variant: consistent` and the
# standard remedies for parameter drift. Otherwise every number is the paper's; see wall.yaml.
name: wall_robust
description: "The wall task for 60 s with the consistent joint-space law, leakage and projection"
duration: 60.0                 # s: long enough to show that the estimates stay bounded
control_period: 1.0e-4         # s: 10 kHz, so that ε = 1 ms is ten ticks (our choice)
substeps: 1                    # plant RK4 steps per control tick (our choice; see docs)
record_period: 1.0e-3          # s
gravity: [0.0, -9.81, 0.0]     # m/s²: the arm moves in the x–y plane, g along −y
task:
  frame: ee                    # tool frame at the tip of link 2
  axes: [x, y]
initial:
  tool_position: [-0.059, 1.259]   # m, Section 6
  ik_seed: [0.5, 1.5]              # rad: selects the branch q2 ≥ 0 of eq. (78)
trajectory:                    # eq. (77)
  - cosine_blend: { from: 0.0, to: 1.3, start: 0.0, duration: 3.0 }
  - constant: { value: 1.3 }
environment:                   # eq. (80): the wall x ≥ 1.29 m
  - half_space: { point: [1.29, 0.0, 0.0], normal: [-1.0, 0.0, 0.0], stiffness: 1.0e5, damping: 0.0 }
tool: point
disturbance:                   # φ(t), eq. (3): ≈ 10 % of u_max = 40 V, from t = 1.5 s
  - step: { amplitude: 4.0, start: 1.5 }
  - step: { amplitude: 4.0, start: 1.5 }
controller:
  variant: consistent
  impedance:                   # eq. (25)
    mass: [5.4, 5.4]           # M_R, N·s²/m
    damping: [1500.0, 1500.0]  # B_R, N·s/m
    stiffness: [500.0, 500.0]  # K_R, N/m
  k1: [125.0, 125.0]
  k2: [2.8, 4.0]
  # Γ for Appendix A's P = [R J_m/(K_m r), κ(I₂+m₂l_c2²), κ(I₁+m₁l_c1²+m₂l₁²), κ m₂l_c2,
  # κ(m₁l_c1+m₂l₁), R B_m/(K_m r)+K_b/r]: diag(0.01 I₅, 0.1)
  gamma: [0.01, 0.01, 0.01, 0.01, 0.01, 0.1]
  gamma_eta: 0.1
  sigma: 0.2
  delta: 0.1
  epsilon: 1.0e-3              # s
  gamma_f: 4.0                 # 5× the paper's 0.8: the fuzzy estimator removes the steady-state
                               # error in contact; with 0.8 the force enters ±10 % only at ≈ 10 s
  sigma_f: 0.55
  initial_parameter_scale: 1.1 # P̂(0) = 1.1 P
  parameters:
    drop_nominal_zeros: true   # adapt the six of Appendix A (m·c_y of both links is zero)
  # Standard remedies against parameter drift (docs/controller.md §3): σ-modification towards
  # P̂(0) and 0, and projection of P̂ onto [0.5, 2]·P̂(0).
  leakage:
    parameters: 0.01
    fuzzy: 0.01
    eta: 0.01
  projection:
    lower: 0.5
    upper: 2.0
