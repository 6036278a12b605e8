# robots/prismatic_branch.motors.yaml: drives of the synthetic loader test robot.
# For the prismatic joint `slide` the gear ratio is a lead-screw ratio in
# m/rad (link speed in m/s per motor rad/s): r = 0.005 m/rad is a lead of
# 2π·0.005 = 31.4 mm per motor turn, and the "torque" limits are forces in N.
# Stall effort on the link side = K_m * u_max / R / r.
defaults:
  resistance: 2.0           # Ω
  inductance: 0.001         # H
  back_emf_constant: 0.02   # V·s/rad
  torque_constant: 0.02     # N·m/A
  rotor_inertia: 2.0e-6     # kg·m² (motor side)
  rotor_damping: 5.0e-5     # N·m·s/rad (motor side)
  gear_ratio: 0.01          # 100:1
  voltage_limit: 12.0       # V
joints:
  # lead-screw axis: stall force 0.08*24/1.0/0.005 = 384 N; no-load 1.5 m/s.
  # Worst-case gravity (g along -z): 0.00 N (horizontal axis)
  slide:
    resistance: 1.0
    back_emf_constant: 0.08
    torque_constant: 0.08
    rotor_inertia: 4.0e-5   # reflected: 4e-5 / 0.005² = 1.6 kg
    rotor_damping: 4.0e-4
    gear_ratio: 0.005       # m/rad
    voltage_limit: 24.0
  # stall 0.03*24/2.0/0.01 = 36 N·m; no-load 8 rad/s.
  # Worst-case gravity: 0.00 N·m (vertical axis)
  spin:
    back_emf_constant: 0.03
    torque_constant: 0.03
    rotor_inertia: 5.0e-6
    rotor_damping: 1.0e-4
    voltage_limit: 24.0
  # defaults: stall 0.02*12/2.0/0.01 = 12 N·m; no-load 6 rad/s.
  # Worst-case gravity: 0.03 N·m (0.1 kg at 0.03 m)
  finger_left_joint: {}
  # defaults. Worst-case gravity: 0.03 N·m
  finger_right_joint: {}
