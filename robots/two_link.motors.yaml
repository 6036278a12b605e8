# robots/two_link.motors.yaml: Table 2 of the paper, both motors identical.
# Stall torque on the link side: K_m * u_max / R / r = 0.26 * 40 / 1.6 / 0.02 = 325 N·m.
# Worst-case gravity torque (gravity -y, arm stretched horizontally, g = 9.81):
#   shoulder: (15 * 0.5 + 6 * 1.5) * 9.81 = 161.9 N·m
#   elbow:    6 * 0.5 * 9.81              =  29.4 N·m
defaults:
  resistance: 1.6          # R, Ω
  inductance: 0.001        # L, H
  back_emf_constant: 0.26  # K_b, V·s/rad
  torque_constant: 0.26    # K_m, N·m/A
  rotor_inertia: 0.0002    # J_m, kg·m² (motor side)
  rotor_damping: 0.001     # B_m, N·m·s/rad (motor side)
  gear_ratio: 0.02         # r, link speed / motor speed
  voltage_limit: 40.0      # u_max, V
joints:
  shoulder: {}   # worst-case gravity 161.9 N·m < stall 325 N·m
  elbow: {}      # worst-case gravity  29.4 N·m < stall 325 N·m
