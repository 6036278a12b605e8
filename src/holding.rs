//! Can each motor hold the arm against gravity? At rest the armature current of joint i is
//! `I = r τ / K_m` and the voltage it takes is `R I`, so a drive holds a static load |τ| only
//! up to its link-side stall torque `K_m u_max / (R r)`. This module finds, for every joint, the
//! largest gravity torque |G_i(q)| over the joint limits and the configuration where it occurs.
//!
//! The search is a seeded sampling of the limit box followed by coordinate-wise refinement on
//! a fine 1-D grid per joint (gravity torques are smooth, low-order trigonometric polynomials
//! of q, so this finds the maximum to well below a percent; a test checks it against the
//! closed form of the two-link arm). Unlimited revolute joints range over [−π, π], unlimited
//! prismatic joints over [−1, 1] m.

use mrimp_dynamics::model::JointKind;
use mrimp_dynamics::rnea::gravity;
use mrimp_dynamics::{Data, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Random configurations drawn before the refinement.
const SAMPLES: usize = 2048;
/// Grid points per coordinate in one refinement sweep.
const GRID: usize = 97;
/// Refinement sweeps over all coordinates.
const SWEEPS: usize = 3;

/// The largest gravity torque of one joint over its limits.
#[derive(Clone, Debug, PartialEq)]
pub struct WorstGravityLoad {
    /// |G_i| (N·m, N for a prismatic joint).
    pub torque: f64,
    /// Where it occurs (model order, rad or m).
    pub q: Vec<f64>,
}

/// The search range of each joint.
fn ranges(model: &Model) -> Vec<(f64, f64)> {
    model
        .joints()
        .iter()
        .map(|j| {
            let (lo, hi) = (j.limits.lower, j.limits.upper);
            let default = match j.kind {
                JointKind::Revolute => std::f64::consts::PI,
                JointKind::Prismatic => 1.0,
            };
            (
                if lo.is_finite() { lo } else { -default },
                if hi.is_finite() { hi } else { default },
            )
        })
        .collect()
}

/// For every joint, the largest |G_i(q)| over the joint limits (the model's gravity).
pub fn worst_gravity_loads(model: &Model) -> Vec<WorstGravityLoad> {
    let n = model.nv();
    let ranges = ranges(model);
    let mut data = Data::new(model);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut worst: Vec<WorstGravityLoad> = (0..n)
        .map(|_| WorstGravityLoad {
            torque: -1.0,
            q: vec![0.0; n],
        })
        .collect();
    let mut q = vec![0.0; n];
    let consider = |q: &[f64], data: &mut Data, worst: &mut [WorstGravityLoad]| {
        let g = gravity(model, data, q);
        for (w, gi) in worst.iter_mut().zip(g.iter()) {
            if gi.abs() > w.torque {
                w.torque = gi.abs();
                w.q.copy_from_slice(q);
            }
        }
    };
    for k in 0..SAMPLES {
        for (qi, &(lo, hi)) in q.iter_mut().zip(&ranges) {
            // the first sample is the centre of the box, the rest uniform in it
            *qi = if k == 0 {
                0.5 * (lo + hi)
            } else {
                rng.random_range(lo..=hi)
            };
        }
        consider(&q, &mut data, &mut worst);
    }
    // refine each joint's maximum coordinate by coordinate
    for (i, w) in worst.iter_mut().enumerate() {
        let mut best = w.clone();
        for _ in 0..SWEEPS {
            for (j, &(lo, hi)) in ranges.iter().enumerate() {
                let mut trial = best.q.clone();
                for s in 0..GRID {
                    trial[j] = lo + (hi - lo) * s as f64 / (GRID - 1) as f64;
                    let t = gravity(model, &mut data, &trial)[i].abs();
                    if t > best.torque {
                        best.torque = t;
                        best.q.copy_from_slice(&trial);
                    }
                }
                trial[j] = best.q[j];
            }
        }
        *w = best;
    }
    worst
}

/// Warnings for the drives that cannot hold their joint's worst gravity load within u_max,
/// each naming the joint, the load, the configuration and the stall torque. Empty for a model
/// without drives.
pub fn holding_warnings(model: &Model) -> Vec<String> {
    if model.drives().is_empty() {
        return Vec::new();
    }
    let loads = worst_gravity_loads(model);
    let mut out = Vec::new();
    for ((joint, drive), load) in model.joints().iter().zip(model.drives()).zip(&loads) {
        let stall = drive.stall_torque();
        if load.torque > stall {
            let unit = match joint.kind {
                JointKind::Revolute => "N·m",
                JointKind::Prismatic => "N",
            };
            let q: Vec<String> = load.q.iter().map(|x| format!("{x:.3}")).collect();
            out.push(format!(
                "joint '{}': its motor cannot hold the arm against gravity within u_max: the \
                 gravity load reaches {:.4} {unit} at q = [{}] (model order), above the stall \
                 torque K_m·u_max/(R·r) = {:.4} {unit}",
                joint.name,
                load.torque,
                q.join(", "),
                stall
            ));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    fn two_link() -> Model {
        let urdf = Path::new(env!("CARGO_MANIFEST_DIR")).join("robots/two_link.urdf");
        match mrimp_urdf::load_robot(&urdf, None, mrimp_urdf::DriveRequirement::Required) {
            Ok(r) => r
                .model
                .with_gravity(nalgebra::Vector3::new(0.0, -9.81, 0.0)),
            Err(e) => panic!("{e}"),
        }
    }

    /// The two-link arm in its plane with g along −y: |G₂| peaks at g m₂ l_c2 (link 2
    /// horizontal), |G₁| at g (m₁ l_c1 + m₂ (l₁ + l_c2)) (both horizontal, if the limits allow).
    #[test]
    fn two_link_maxima_match_the_closed_form() {
        let model = two_link();
        let g = 9.81;
        // Table 1's masses and lengths, read from the model
        let (b1, b2) = (model.inertia(0), model.inertia(1));
        let (m1, m2) = (b1.mass, b2.mass);
        let lc1 = b1.first_moment.norm() / m1;
        let lc2 = b2.first_moment.norm() / m2;
        let l1 = model.joint(1).placement.trans.norm();
        let loads = worst_gravity_loads(&model);
        let expected2 = g * m2 * lc2;
        let expected1 = g * (m1 * lc1 + m2 * (l1 + lc2));
        let limits_allow_horizontal = model.joints().iter().all(|j| {
            j.limits.lower <= -std::f64::consts::FRAC_PI_2
                && j.limits.upper >= std::f64::consts::FRAC_PI_2
        });
        assert!(limits_allow_horizontal, "test assumes wide joint limits");
        assert!(
            (loads[1].torque - expected2).abs() <= 1e-6 * expected2,
            "{} vs {expected2}",
            loads[1].torque
        );
        assert!(
            (loads[0].torque - expected1).abs() <= 1e-6 * expected1,
            "{} vs {expected1}",
            loads[0].torque
        );
    }

    #[test]
    fn a_weak_motor_is_named_and_a_strong_one_is_not() {
        let model = two_link();
        let loads = worst_gravity_loads(&model);
        // scale each drive's voltage limit so that joint 0 holds at 0.5× and joint 1 at 2×
        // its worst load
        let drives: Vec<_> = model
            .drives()
            .iter()
            .zip([0.5, 2.0])
            .zip(&loads)
            .map(|((d, factor), load)| {
                let mut d = *d;
                d.voltage_limit *= factor * load.torque / d.stall_torque();
                d
            })
            .collect();
        let model = match model.with_drives(drives) {
            Ok(m) => m,
            Err(e) => panic!("{e}"),
        };
        let w = holding_warnings(&model);
        assert_eq!(w.len(), 1, "{w:?}");
        assert!(w[0].contains("joint 'shoulder'") || w[0].contains(&model.joint(0).name));
        assert!(w[0].contains("stall torque"));
    }
}
