//! What [`crate::ModelBuilder::build`] learns about a model once so that the hot loops can
//! skip work: coordinate joint axes, unbranched chains and planarity.

use nalgebra::{Matrix3, Vector3};

use crate::model::Joint;
use crate::planar::PlanarJoint;

/// A joint axis ±e_k (exactly, after normalisation) or any other direction. Most URDF axes are
/// coordinate axes, for which the joint rotation and the subspace need no general products.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum AxisKind {
    Coordinate { k: usize, sign: f64 },
    General,
}

impl AxisKind {
    fn of(axis: &Vector3<f64>) -> Self {
        for k in 0..3 {
            let others_zero = (0..3).all(|m| m == k || axis[m] == 0.0);
            if others_zero && axis[k].abs() == 1.0 {
                return AxisKind::Coordinate { k, sign: axis[k] };
            }
        }
        AxisKind::General
    }
}

/// A placement rotation P whose columns are ±e_r, the usual URDF `rpy` of multiples of π/2.
/// `cols[j] = (r, sign)`: column j of P is `sign·e_r`, so column j of `W P` is `sign·W[:, r]`
/// and the world rotation `W_λ P Rot(q)` needs no 3×3 product.
///
/// `rpy = (π/2, 0, 0)` gives entries like cos(π/2) = 6.1e-17 rather than 0; entries within
/// `PERMUTATION_TOLERANCE` of 0 or ±1 are taken as exact, which changes world placements by
/// that much (a few ulp of 1), far below every tolerance of the algorithms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SignedPermutation {
    pub(crate) cols: [(usize, f64); 3],
}

const PERMUTATION_TOLERANCE: f64 = 1e-15;

impl SignedPermutation {
    /// `w · P`: column j is `sign_j · w[:, r_j]`.
    #[inline(always)]
    pub(crate) fn right_of(&self, w: &Matrix3<f64>) -> Matrix3<f64> {
        let col = |j: usize| {
            let (r, sign) = self.cols[j];
            w.fixed_view::<3, 1>(0, r) * sign
        };
        Matrix3::from_columns(&[col(0), col(1), col(2)])
    }

    fn of(rot: &Matrix3<f64>) -> Option<Self> {
        let mut cols = [(0, 1.0); 3];
        let mut used = [false; 3];
        for (j, col) in cols.iter_mut().enumerate() {
            let mut found = None;
            for r in 0..3 {
                let x = rot[(r, j)];
                if (x.abs() - 1.0).abs() <= PERMUTATION_TOLERANCE {
                    found = Some((r, x.signum()));
                } else if x.abs() > PERMUTATION_TOLERANCE {
                    return None;
                }
            }
            let (r, sign) = found?;
            if used[r] {
                return None;
            }
            used[r] = true;
            *col = (r, sign);
        }
        Some(Self { cols })
    }
}

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Structure {
    pub(crate) axis_kinds: Vec<AxisKind>,
    /// Per joint, `Some` when its placement rotation is a signed permutation.
    pub(crate) placement_perms: Vec<Option<SignedPermutation>>,
    /// Every body's parent is the previous body (an unbranched chain from the base): every
    /// entry of D is then written by CRBA, none needs zeroing.
    pub(crate) is_chain: bool,
    /// `Some` when the whole model is planar (see [`crate::planar`]).
    pub(crate) planar: Option<Vec<PlanarJoint>>,
}

impl Structure {
    pub(crate) fn new(joints: &[Joint]) -> Self {
        Self {
            axis_kinds: joints.iter().map(|j| AxisKind::of(&j.axis)).collect(),
            placement_perms: joints
                .iter()
                .map(|j| SignedPermutation::of(&j.placement.rot))
                .collect(),
            is_chain: joints
                .iter()
                .enumerate()
                .all(|(i, j)| j.parent == i.checked_sub(1)),
            planar: joints
                .iter()
                .map(PlanarJoint::of)
                .collect::<Option<Vec<_>>>()
                .map(|mut planar| {
                    // parents precede children
                    for i in 0..planar.len() {
                        let base = planar[i].parent.map_or(0.0, |p| planar[p].height);
                        planar[i].height = base + planar[i].trans.z;
                    }
                    planar
                }),
        }
    }

    /// Every fast path off, to test them against the general code.
    pub(crate) fn general(mut self) -> Self {
        self.axis_kinds.fill(AxisKind::General);
        self.placement_perms.fill(None);
        self.planar = None;
        self
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coordinate_axes_are_recognised() {
        assert_eq!(
            AxisKind::of(&Vector3::new(0.0, -1.0, 0.0)),
            AxisKind::Coordinate { k: 1, sign: -1.0 }
        );
        assert_eq!(
            AxisKind::of(&Vector3::new(0.6, 0.8, 0.0)),
            AxisKind::General
        );
    }

    #[test]
    fn signed_permutations_are_recognised() {
        let rpy = |r: [f64; 3]| crate::spatial::rotation_rpy(r);
        let half_pi = std::f64::consts::FRAC_PI_2;
        let p = SignedPermutation::of(&rpy([half_pi, 0.0, 0.0])).map(|p| p.cols);
        // Rx(π/2): columns e_x, e_z, −e_y
        assert_eq!(p, Some([(0, 1.0), (2, 1.0), (1, -1.0)]));
        let p = SignedPermutation::of(&rpy([half_pi, std::f64::consts::PI, -half_pi]));
        assert!(p.is_some());
        assert_eq!(SignedPermutation::of(&rpy([0.3, 0.0, 0.0])), None);
        assert_eq!(SignedPermutation::of(&rpy([1e-14, 0.0, 0.0])), None);
    }
}
