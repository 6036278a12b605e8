# robots/ur5.motors.yaml: drives for the UR5 model.
# Universal Robots does not publish its motor constants; these are plausible
# geared DC motors of the right size (not UR's actual drives). Two motor types:
#   defaults ("size 3", shoulder_pan, shoulder_lift, elbow; effort limit 150 N·m):
#     stall torque on the link side K_m*u_max/R/r = 0.1*48/1.0/0.01 = 480 N·m,
#     no-load link speed r*u_max/K_b = 4.8 rad/s (limit pi rad/s),
#     reflected rotor inertia J_m/r² = 0.6 kg·m².
#   wrist ("size 1", wrist_1..3; effort limit 28 N·m), overridden per joint:
#     stall 0.05*24/2.0/0.01 = 60 N·m, no-load 4.8 rad/s, reflected 0.15 kg·m².
# Worst-case gravity torque per joint (g = 9.81 m/s² along -z of base_link):
# the maximum over the joint ranges of |sum over outboard links of
# axis · (c_i - p_joint) × m_i g|, found by sampling and grid refinement;
# for the shoulder and elbow it is the arm stretched horizontally.
defaults:
  resistance: 1.0           # R, Ω
  inductance: 0.001         # L, H
  back_emf_constant: 0.1    # K_b, V·s/rad
  torque_constant: 0.1      # K_m, N·m/A
  rotor_inertia: 6.0e-5     # J_m, kg·m² (motor side)
  rotor_damping: 5.0e-4     # B_m, N·m·s/rad (motor side)
  gear_ratio: 0.01          # r, 100:1
  voltage_limit: 48.0       # u_max, V
joints:
  shoulder_pan_joint: {}    # gravity 0.00 N·m (vertical axis); stall 480 N·m
  shoulder_lift_joint: {}   # gravity 54.96 N·m; stall 480 N·m
  elbow_joint: {}           # gravity 17.03 N·m; stall 480 N·m
  wrist_1_joint:            # gravity 1.52 N·m; stall 60 N·m
    resistance: 2.0
    back_emf_constant: 0.05
    torque_constant: 0.05
    rotor_inertia: 1.5e-5
    rotor_damping: 1.5e-4
    voltage_limit: 24.0
  wrist_2_joint:            # gravity 0.34 N·m; stall 60 N·m
    resistance: 2.0
    back_emf_constant: 0.05
    torque_constant: 0.05
    rotor_inertia: 1.5e-5
    rotor_damping: 1.5e-4
    voltage_limit: 24.0
  wrist_3_joint:            # gravity 0.00 N·m (COM on the axis); stall 60 N·m
    resistance: 2.0
    back_emf_constant: 0.05
    torque_constant: 0.05
    rotor_inertia: 1.5e-5
    rotor_damping: 1.5e-4
    voltage_limit: 24.0
