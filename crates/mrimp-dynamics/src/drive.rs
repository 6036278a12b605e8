//! Geared permanent-magnet DC drive of one joint: eqs. (2) and (3).

/// Electrical and mechanical data of one joint's motor and gear (Table 2 of the paper).
///
/// Eq. (2): `J_m r⁻¹ q̈ + B_m r⁻¹ q̇ + r τ_r = K_m I_a`;
/// eq. (3): `v = R I_a + L İ_a + K_b r⁻¹ q̇ + φ(t)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Drive {
    /// Armature resistance R (Ω).
    pub resistance: f64,
    /// Armature inductance L (H).
    pub inductance: f64,
    /// Back-EMF constant K_b (V·s/rad).
    pub back_emf_constant: f64,
    /// Torque constant K_m (N·m/A).
    pub torque_constant: f64,
    /// Rotor inertia J_m (kg·m²), motor side.
    pub rotor_inertia: f64,
    /// Rotor viscous damping B_m (N·m·s/rad), motor side.
    pub rotor_damping: f64,
    /// Gear ratio r = link speed / motor speed (the paper's r = 0.02).
    pub gear_ratio: f64,
    /// Supply voltage limit u_max (V).
    pub voltage_limit: f64,
}

impl Drive {
    /// Field names in the order used by [`Drive::validate`] errors and the sidecar file.
    pub const FIELDS: [&'static str; 8] = [
        "resistance",
        "inductance",
        "back_emf_constant",
        "torque_constant",
        "rotor_inertia",
        "rotor_damping",
        "gear_ratio",
        "voltage_limit",
    ];

    /// Checks physical validity; on failure returns the field name and its value.
    pub fn validate(&self) -> Result<(), (&'static str, f64)> {
        let strictly_positive = [
            ("resistance", self.resistance),
            ("inductance", self.inductance),
            ("torque_constant", self.torque_constant),
            ("gear_ratio", self.gear_ratio),
            ("voltage_limit", self.voltage_limit),
        ];
        for (name, v) in strictly_positive {
            if !(v.is_finite() && v > 0.0) {
                return Err((name, v));
            }
        }
        let non_negative = [
            ("back_emf_constant", self.back_emf_constant),
            ("rotor_inertia", self.rotor_inertia),
            ("rotor_damping", self.rotor_damping),
        ];
        for (name, v) in non_negative {
            if !(v.is_finite() && v >= 0.0) {
                return Err((name, v));
            }
        }
        Ok(())
    }

    /// Rotor inertia seen at the link, J_m / r² (kg·m²), from eq. (7).
    #[inline]
    pub fn reflected_inertia(&self) -> f64 {
        self.rotor_inertia / (self.gear_ratio * self.gear_ratio)
    }

    /// Rotor damping seen at the link, B_m / r² (N·m·s/rad), from eq. (7).
    #[inline]
    pub fn reflected_damping(&self) -> f64 {
        self.rotor_damping / (self.gear_ratio * self.gear_ratio)
    }

    /// Link-side torque per ampere, K_m / r (N·m/A).
    #[inline]
    pub fn torque_per_amp(&self) -> f64 {
        self.torque_constant / self.gear_ratio
    }

    /// Link-side stall torque at the voltage limit, K_m u_max / (R r) (N·m).
    pub fn stall_torque(&self) -> f64 {
        self.torque_constant * self.voltage_limit / (self.resistance * self.gear_ratio)
    }

    /// Link-side no-load speed at the voltage limit, u_max r / K_b (rad/s or m/s); +inf without
    /// back-EMF.
    pub fn no_load_speed(&self) -> f64 {
        if self.back_emf_constant > 0.0 {
            self.voltage_limit * self.gear_ratio / self.back_emf_constant
        } else {
            f64::INFINITY
        }
    }

    /// Voltage per unit of link-side torque in steady state, `R K_m⁻¹ r` (V/(N·m)): the factor
    /// that turns torques into voltages in eqs. (27)–(30).
    #[inline]
    pub fn volts_per_link_torque(&self) -> f64 {
        self.resistance * self.gear_ratio / self.torque_constant
    }

    /// True when every field is bitwise equal: such joints share voltage-level parameters.
    pub fn same_as(&self, other: &Drive) -> bool {
        self == other
    }
}
