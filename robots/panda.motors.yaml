# robots/panda.motors.yaml: drives for the Franka Emika Panda model.
# Franka does not publish its motor constants; these are plausible geared DC
# motors (not Franka's actual drives). The rotor inertias are chosen so that
# J_m / r² equals the reflected inertias Franka gives for the FR3 axes
# (0.605721456, 0.462474144, 0.205544064 kg·m², as quoted in Drake's
# manipulation/models/franka_description/README.md). Two motor types:
#   defaults (axes 1-4, effort limit 87 N·m):
#     stall torque on the link side K_m*u_max/R/r = 0.1*48/1.0/0.01 = 480 N·m,
#     no-load link speed r*u_max/K_b = 4.8 rad/s (limit 2.175 rad/s).
#   wrist (axes 5-7, effort limit 12 N·m), overridden per joint:
#     stall 0.05*24/2.0/0.01 = 60 N·m, no-load 4.8 rad/s (limit 2.61 rad/s).
# Worst-case gravity torque per joint (g = 9.81 m/s² along -z of panda_link0,
# hand and fingers included): the maximum over the joint ranges of
# |sum over outboard links of axis · (c_i - p_joint) × m_i g|, found by
# sampling and grid refinement.
defaults:
  resistance: 1.0           # R, Ω
  inductance: 0.001         # L, H
  back_emf_constant: 0.1    # K_b, V·s/rad
  torque_constant: 0.1      # K_m, N·m/A
  rotor_inertia: 6.05721456e-5   # J_m, kg·m² (motor side); 0.6057 kg·m² reflected
  rotor_damping: 5.0e-4     # B_m, N·m·s/rad (motor side)
  gear_ratio: 0.01          # r, 100:1
  voltage_limit: 48.0       # u_max, V
joints:
  panda_joint1: {}          # gravity 0.00 N·m (vertical axis); stall 480 N·m
  panda_joint2: {}          # gravity 57.02 N·m; stall 480 N·m
  panda_joint3:             # gravity 30.77 N·m; stall 480 N·m
    rotor_inertia: 4.62474144e-5   # 0.4625 kg·m² reflected
  panda_joint4:             # gravity 23.44 N·m; stall 480 N·m
    rotor_inertia: 4.62474144e-5
  panda_joint5:             # gravity 3.08 N·m; stall 60 N·m
    resistance: 2.0
    back_emf_constant: 0.05
    torque_constant: 0.05
    rotor_inertia: 2.05544064e-5   # 0.2055 kg·m² reflected
    rotor_damping: 1.5e-4
    voltage_limit: 24.0
  panda_joint6:             # gravity 2.87 N·m; stall 60 N·m
    resistance: 2.0
    back_emf_constant: 0.05
    torque_constant: 0.05
    rotor_inertia: 2.05544064e-5
    rotor_damping: 1.5e-4
    voltage_limit: 24.0
  panda_joint7:             # gravity 0.03 N·m; stall 60 N·m
    resistance: 2.0
    back_emf_constant: 0.05
    torque_constant: 0.05
    rotor_inertia: 2.05544064e-5
    rotor_damping: 1.5e-4
    voltage_limit: 24.0
