# robots/three_link.motors.yaml: drives of the synthetic three-joint test arm.
# Plausible small geared DC motors (not a catalogue part). Two motor types:
#   defaults: a 24 V motor for the yaw and shoulder axes,
#   elbow_pitch: a smaller, lighter 24 V motor.
# Stall torque on the link side = K_m * u_max / R / r.
# No-load link speed = r * u_max / K_b.  Reflected rotor inertia = J_m / r².
defaults:
  resistance: 1.0           # Ω
  inductance: 0.001         # H
  back_emf_constant: 0.08   # V·s/rad
  torque_constant: 0.08     # N·m/A
  rotor_inertia: 4.0e-5     # kg·m² (motor side); 0.4 kg·m² reflected
  rotor_damping: 4.0e-4     # N·m·s/rad (motor side)
  gear_ratio: 0.01          # 100:1
  voltage_limit: 24.0       # V
joints:
  # stall 0.08*24/1.0/0.01 = 192 N·m; no-load 3.0 rad/s.
  # Worst-case gravity (g = 9.81 along -z): 0.00 N·m (vertical axis)
  base_yaw: {}
  # stall 192 N·m.
  # Worst-case gravity: 15.16 N·m (arm stretched horizontally)
  shoulder_pitch: {}
  # small motor: stall 0.05*24/2.0/0.01 = 60 N·m; no-load 4.8 rad/s.
  # Worst-case gravity: 2.65 N·m (forearm horizontal)
  elbow_pitch:
    resistance: 2.0
    back_emf_constant: 0.05
    torque_constant: 0.05
    rotor_inertia: 1.5e-5
    rotor_damping: 2.0e-4
