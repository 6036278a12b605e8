//! Frame Jacobian J and its rate J̇ of a planar model (every joint revolute about ±z, every
//! placement a rotation about z; see `planar.rs`), from the world joint origins alone.
//!
//! Column j of J is `(σ_j e_z, σ_j e_z × d_j)` with σ_j the axis sign, `d_j = p − o_j` from
//! the world origin o_j of joint j to the frame origin p. The axis stays e_z, so the angular
//! rows of J̇ are zero, and `ḋ_j = S_j + Ω_λ(j) e_z × d_j`: `S_j = Σ_{k ⪰ j} J_lin,k q̇_k`, the
//! motion of p due to the joints from j out to the frame's body, plus the rotation of the whole
//! segment at the parent's angular velocity `Ω_λ(j) = Σ_{k ≺ j} σ_k q̇_k`. With
//! `e_z × d_j = σ_j J_lin,j` that gives `J̇_lin,j = σ_j e_z × S_j − Ω_λ(j) d_j`, a suffix sum over
//! J's own columns: no body velocities, no rotations.
//!
//! The frame placement on its body may be any transform (only its origin enters J). The linear
//! rows of J equal the general [`crate::jacobian::frame_jacobian_from_kinematics`] exactly (the
//! general cross product with `a = (0, 0, σ)` reduces to the same two products); J̇ agrees with
//! the general formula to rounding. `tests` compares both with the general path.

use nalgebra::{Matrix3, Vector3};

use crate::data::Data;
use crate::kinematics::frame_origin;
use crate::model::Model;
use crate::planar::compact_world;

/// J of frame `frame_id` into `data.jacobian` from planar kinematics in `data.world_x_body`;
/// returns the frame's world origin p (for J̇).
pub(crate) fn frame_jacobian(model: &Model, data: &mut Data, frame_id: usize) -> [f64; 3] {
    // (slice fills: nalgebra's element iterator costs more than the rest of J for small n)
    let p = frame_origin(model, data, frame_id);
    let jac = data.jacobian.as_mut_slice();
    jac.fill(0.0);
    let Some(body) = model.frame(frame_id).body else {
        return p;
    };
    for &j in model.ancestors(body) {
        let sign = model.joint(j).axis.z;
        let o = &data.world_x_body[j].trans;
        let col = &mut jac[6 * j..6 * j + 6];
        // σ e_z × (p − o) with the general code's operand order, so the values are identical
        col[2] = sign;
        col[3] = 0.0 - sign * (p[1] - o.y);
        col[4] = sign * (p[0] - o.x) - 0.0;
    }
    p
}

/// J into `data.jacobian` and J̇ into `data.jacobian_dot` from planar kinematics in
/// `data.world_x_body` and the joint velocities `qd`; returns the frame's world origin p.
pub(crate) fn frame_jacobian_time_derivative(
    model: &Model,
    data: &mut Data,
    qd: &[f64],
    frame_id: usize,
) -> [f64; 3] {
    let p = frame_jacobian(model, data, frame_id);
    let jac_dot = data.jacobian_dot.as_mut_slice();
    jac_dot.fill(0.0);
    let Some(body) = model.frame(frame_id).body else {
        return p;
    };
    let jac = data.jacobian.as_slice();
    let ancestors = model.ancestors(body);
    let mut omega = 0.0;
    for &j in ancestors {
        omega += jac[6 * j + 2] * qd[j];
    }
    // ancestors are listed body-first: S_j and Σ_{k ⪰ j} σ_k q̇_k accumulate towards the base
    let (mut sx, mut sy) = (0.0, 0.0);
    for &j in ancestors {
        let (sign, jx, jy) = (jac[6 * j + 2], jac[6 * j + 3], jac[6 * j + 4]);
        sx += jx * qd[j];
        sy += jy * qd[j];
        omega -= sign * qd[j];
        // −Ω d with d = σ (J_y, −J_x)
        jac_dot[6 * j + 3] = -sign * sy - omega * jy;
        jac_dot[6 * j + 4] = sign * sx + omega * jx;
    }
    p
}

/// Frame origin p, the rows (ω_z, ẋ, ẏ) of J and the rows (ẍ, ÿ) of J̇ of frame `frame_id`
/// of a planar model of N joints, from the compact placements that
/// [`crate::planar::fixed_kinematics`] left in `data` at the current q and the joint velocities
/// `qd`: [`frame_jacobian_time_derivative`] with the same arithmetic in the same order (the
/// rows it leaves in `data.jacobian` rows 2, 3, 4 and `data.jacobian_dot` rows 3, 4, bit for
/// bit; every other row of both is zero for a planar model). Columns of joints that do not
/// move the frame are zero.
#[inline(always)]
pub(crate) fn frame_rates_fixed<const N: usize>(
    model: &Model,
    data: &Data,
    qd: &[f64],
    frame_id: usize,
) -> ([f64; 3], [[f64; N]; 3], [[f64; N]; 2]) {
    let qd = &qd[..N];
    let (mut jac, mut jac_dot) = ([[0.0; N]; 3], [[0.0; N]; 2]);
    let frame = model.frame(frame_id);
    let Some(body) = frame.body else {
        let t = &frame.placement.trans;
        return ([t.x, t.y, t.z], jac, jac_dot);
    };
    // `frame_origin` on the body's world transform as `kinematics` builds it (nalgebra's
    // product, so the same rounding, zero entries included)
    let ([c, s, x, y], z) = compact_world(data, body);
    let rot = Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0);
    let p = rot * frame.placement.trans + Vector3::new(x, y, z);
    let p = [p.x, p.y, p.z];
    let ancestors = model.ancestors(body);
    let mut omega = 0.0;
    for &j in ancestors {
        let sign = model.joint(j).axis.z;
        let ([_, _, ox, oy], _) = compact_world(data, j);
        jac[0][j] = sign;
        jac[1][j] = 0.0 - sign * (p[1] - oy);
        jac[2][j] = sign * (p[0] - ox) - 0.0;
        omega += sign * qd[j];
    }
    let (mut sx, mut sy) = (0.0, 0.0);
    for &j in ancestors {
        let (sign, jx, jy) = (jac[0][j], jac[1][j], jac[2][j]);
        sx += jx * qd[j];
        sy += jy * qd[j];
        omega -= sign * qd[j];
        jac_dot[0][j] = -sign * sy - omega * jy;
        jac_dot[1][j] = sign * sx + omega * jx;
    }
    (p, jac, jac_dot)
}

#[cfg(test)]
mod tests {
    use crate::jacobian::{frame_jacobian, frame_jacobian_time_derivative};
    use crate::random::{random_planar_joints, random_state, rng};
    use crate::spatial::rotation_rpy;
    use crate::{Data, Frame, Model, Transform};
    use nalgebra::Vector3;
    use rand::Rng;

    /// A random planar tree (±z axes, placements rotated about z, any offset including z) with
    /// a frame on every body, each at a random full 3D placement, and one on the base.
    fn planar_tree(n: usize, seed: u64) -> Model {
        let mut r = rng(seed);
        let mut b = random_planar_joints(n, 0.4, &mut r);
        for i in 0..n {
            let rpy = [
                r.random_range(-3.1..3.1),
                r.random_range(-1.5..1.5),
                r.random_range(-3.1..3.1),
            ];
            let t = Vector3::new(
                r.random_range(-0.4..0.4),
                r.random_range(-0.4..0.4),
                r.random_range(-0.4..0.4),
            );
            b.add_frame(Frame {
                name: format!("f{i}"),
                body: Some(i),
                placement: Transform::new(rotation_rpy(rpy), t),
            });
        }
        b.add_frame(Frame {
            name: "on_base".into(),
            body: None,
            placement: Transform::from_xyz_rpy([0.3, 0.1, 0.2], [0.1, 0.2, 0.3]),
        });
        b.gravity(Vector3::new(0.0, -9.81, 0.0));
        b.build().expect("valid planar model")
    }

    /// J and J̇ of every frame of random planar trees against the general spatial code (every
    /// fast path off), with velocities up to ±2 rad/s and q spanning the joint range.
    #[test]
    fn planar_jacobian_and_rate_equal_the_general_path() {
        let mut checked = 0;
        for (k, n) in [1, 2, 3, 4, 6, 9].into_iter().enumerate() {
            let fast = planar_tree(n, 900 + k as u64);
            let general = fast.clone().without_fast_paths();
            assert!(fast.is_planar() && !general.is_planar());
            let (mut df, mut dg) = (Data::new(&fast), Data::new(&general));
            let mut r = rng(77 + k as u64);
            for _ in 0..20 {
                let (q, qd, _) = random_state(&fast, &mut r);
                for frame in 0..fast.frames().len() {
                    frame_jacobian_time_derivative(&fast, &mut df, &q, &qd, frame);
                    frame_jacobian_time_derivative(&general, &mut dg, &q, &qd, frame);
                    let scale = 1.0 + dg.jacobian_dot.amax();
                    let err_dot = (&df.jacobian_dot - &dg.jacobian_dot).amax();
                    assert!(
                        err_dot <= 1e-13 * scale,
                        "J̇, n = {n}, frame {frame}: {err_dot}"
                    );
                    let err = (&df.jacobian - &dg.jacobian).amax();
                    assert!(
                        err <= 1e-13 * (1.0 + dg.jacobian.amax()),
                        "J, n = {n}: {err}"
                    );
                    // J alone, from a configuration the fast kinematics put in `df`
                    frame_jacobian(&fast, &mut df, &q, frame);
                    frame_jacobian(&general, &mut dg, &q, frame);
                    let err = (&df.jacobian - &dg.jacobian).amax();
                    assert!(
                        err <= 1e-13 * (1.0 + dg.jacobian.amax()),
                        "J, n = {n}: {err}"
                    );
                    checked += 1;
                }
            }
        }
        assert!(checked > 500);
    }

    /// The origin that J and J̇ return is `frame_origin` on the placements they leave, bit for
    /// bit, on every frame (the one on the base too), planar and general path.
    #[test]
    fn returned_origin_is_the_frame_origin() {
        use crate::jacobian::frame_jacobian_time_derivative_and_origin;
        use crate::kinematics::frame_origin;
        let mut checked = 0;
        for (k, n) in [1, 2, 3, 6].into_iter().enumerate() {
            let fast = planar_tree(n, 950 + k as u64);
            for model in [fast.clone(), fast.without_fast_paths()] {
                let mut data = Data::new(&model);
                let mut r = rng(31 + k as u64);
                for _ in 0..10 {
                    let (q, qd, _) = random_state(&model, &mut r);
                    for frame in 0..model.frames().len() {
                        let p = frame_jacobian_time_derivative_and_origin(
                            &model, &mut data, &q, &qd, frame,
                        );
                        let expected = frame_origin(&model, &data, frame);
                        assert_eq!(p.map(f64::to_bits), expected.map(f64::to_bits));
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 200, "{checked}");
    }

    /// `planar_frame_rates` at N = n against the 3×3 planar path (itself checked against the
    /// general spatial code above), bit for bit, on random planar trees with a frame on every
    /// body and one on the base: the origin, all six rows of J and J̇, and Y_SL's visible
    /// columns from its compact placements against those from the transforms; `None` for a
    /// joint count other than N and for a model that is not planar.
    #[test]
    fn fixed_size_rates_and_regressor_are_the_transform_path() {
        use crate::jacobian::{frame_jacobian_time_derivative_and_origin, planar_frame_rates};
        use crate::regressor::{
            planar_slotine_li_regressor_from_kinematics, planar_slotine_li_regressor_from_rates,
        };
        fn check<const N: usize>(seed: u64) -> usize {
            let model = planar_tree(N, seed);
            let (mut fixed, mut general) = (Data::new(&model), Data::new(&model));
            let mut r = rng(seed + 1);
            let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
            let mut checked = 0;
            for _ in 0..10 {
                let (q, qd, qdd_r) = random_state(&model, &mut r);
                let (_, qd_r, _) = random_state(&model, &mut r);
                for frame in 0..model.frames().len() {
                    let rates = planar_frame_rates::<N>(&model, &mut fixed, &q, &qd, frame)
                        .expect("planar, N joints");
                    let origin = frame_jacobian_time_derivative_and_origin(
                        &model,
                        &mut general,
                        &q,
                        &qd,
                        frame,
                    );
                    assert_eq!(bits(&rates.origin()), bits(&origin), "N = {N}");
                    for row in 0..6 {
                        let want: Vec<f64> = general.jacobian.row(row).iter().copied().collect();
                        assert_eq!(bits(&rates.jacobian_row(row)), bits(&want), "N = {N}");
                        let want: Vec<f64> =
                            general.jacobian_dot.row(row).iter().copied().collect();
                        assert_eq!(bits(&rates.jacobian_dot_row(row)), bits(&want), "N = {N}");
                    }
                    let from_rates = planar_slotine_li_regressor_from_rates(
                        &model, &mut fixed, &rates, &qd, &qd_r, &qdd_r,
                    )
                    .clone();
                    let from_transforms = planar_slotine_li_regressor_from_kinematics(
                        &model,
                        &mut general,
                        &qd,
                        &qd_r,
                        &qdd_r,
                    )
                    .expect("planar");
                    assert_eq!(
                        bits(from_rates.as_slice()),
                        bits(from_transforms.as_slice()),
                        "N = {N}"
                    );
                    checked += 1;
                }
            }
            let (z, mut d) = (vec![0.0; N + 1], Data::new(&model));
            let other = planar_tree(N + 1, seed);
            assert!(planar_frame_rates::<N>(&other, &mut d, &z, &z, 0).is_none());
            let spatial = model.clone().without_fast_paths();
            let mut d = Data::new(&spatial);
            assert!(planar_frame_rates::<N>(&spatial, &mut d, &q0(N), &q0(N), 0).is_none());
            checked
        }
        fn q0(n: usize) -> Vec<f64> {
            vec![0.1; n]
        }
        let checked = check::<1>(1)
            + check::<2>(2)
            + check::<3>(3)
            + check::<4>(4)
            + check::<6>(6)
            + check::<7>(7);
        assert!(checked > 200, "{checked}");
    }

    /// J̇ q̇ is the classical acceleration bias of the frame origin (the general
    /// `frame_jdot_qdot`), and J̇ matches a central difference of J along q̇.
    #[test]
    fn planar_rate_is_the_derivative_of_the_jacobian() {
        let model = planar_tree(5, 31);
        let mut data = Data::new(&model);
        let mut r = rng(5);
        let n = model.nv();
        for _ in 0..10 {
            let (q, qd, _) = random_state(&model, &mut r);
            let frame = model.frames().len() - 2;
            frame_jacobian_time_derivative(&model, &mut data, &q, &qd, frame);
            let jdot = data.jacobian_dot.clone();
            let h = 1e-6;
            let shifted = |s: f64| q.iter().zip(&qd).map(|(a, b)| a + s * h * b).collect();
            let (qp, qm): (Vec<f64>, Vec<f64>) = (shifted(1.0), shifted(-1.0));
            frame_jacobian(&model, &mut data, &qp, frame);
            let jp = data.jacobian.clone();
            frame_jacobian(&model, &mut data, &qm, frame);
            let fd = (jp - &data.jacobian) / (2.0 * h);
            assert!((&fd - &jdot).amax() < 1e-7 * (1.0 + jdot.amax()));
            let bias = jdot.clone() * nalgebra::DVector::from_column_slice(&qd);
            let (ang, lin) = crate::jacobian::frame_jdot_qdot(&model, &mut data, &q, &qd, frame);
            for a in 0..3 {
                assert!((bias[a] - ang[a]).abs() < 1e-12 * (1.0 + ang.amax()));
                assert!((bias[3 + a] - lin[a]).abs() < 1e-12 * (1.0 + lin.amax()));
            }
            assert_eq!(jdot.ncols(), n);
        }
    }

    /// Y_SL on the kinematics that J̇ left equals the regressor that computes its own, exactly
    /// (both paths place the bodies with the same code), planar or not.
    #[test]
    fn regressor_from_kinematics_after_the_jacobian_rate_is_the_full_regressor() {
        use crate::random::{random_model, RandomModelSpec};
        use crate::regressor::{slotine_li_regressor, slotine_li_regressor_from_kinematics};
        let models = [
            planar_tree(4, 3),
            planar_tree(7, 4),
            random_model(RandomModelSpec::chain(5), 6),
            random_model(
                RandomModelSpec {
                    branching: 0.4,
                    prismatic: 0.3,
                    ..RandomModelSpec::chain(7)
                },
                8,
            ),
        ];
        for model in &models {
            let (mut a, mut b) = (Data::new(model), Data::new(model));
            let mut r = rng(12);
            for _ in 0..5 {
                let (q, qd, qdd_r) = random_state(model, &mut r);
                let (_, qd_r, _) = random_state(model, &mut r);
                slotine_li_regressor(model, &mut a, &q, &qd, &qd_r, &qdd_r);
                // a different configuration first, so that stale placements would show
                let (q_other, _, _) = random_state(model, &mut r);
                frame_jacobian(model, &mut b, &q_other, 0);
                frame_jacobian_time_derivative(model, &mut b, &q, &qd, 0);
                slotine_li_regressor_from_kinematics(model, &mut b, &qd, &qd_r, &qdd_r);
                assert_eq!(a.regressor, b.regressor);
            }
        }
    }
}
