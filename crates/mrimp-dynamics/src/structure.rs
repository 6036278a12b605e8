//! What [`crate::ModelBuilder::build`] learns about a model once so that the hot loops can
//! skip work: coordinate joint axes, unbranched chains and planarity.

use nalgebra::Vector3;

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

#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Structure {
    pub(crate) axis_kinds: Vec<AxisKind>,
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
            is_chain: joints
                .iter()
                .enumerate()
                .all(|(i, j)| j.parent == i.checked_sub(1)),
            planar: joints.iter().map(PlanarJoint::of).collect(),
        }
    }

    /// Every fast path off, to test them against the general code.
    #[cfg(test)]
    pub(crate) fn general(mut self) -> Self {
        self.axis_kinds.fill(AxisKind::General);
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
}
