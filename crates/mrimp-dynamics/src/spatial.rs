//! Spatial (6D) algebra in Plücker coordinates with named parts.
//!
//! A motion vector is `(ang, lin)` = (angular velocity ω, linear velocity of the point at the
//! frame origin); a force vector is `(ang, lin)` = (moment n about the frame origin, force f).
//! `Transform` `a_X_b` is the pose of frame b in frame a: a point maps as `p_a = rot·p_b + trans`.

use nalgebra::{Matrix3, Vector3};

/// Spatial motion vector (twist or spatial acceleration), coordinates in one frame.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Angular part ω (rad/s or rad/s²).
    pub ang: Vector3<f64>,
    /// Linear part: velocity (or spatial acceleration) of the point at the frame origin.
    pub lin: Vector3<f64>,
}

/// Spatial force vector (wrench), coordinates in one frame.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Moment about the frame origin (N·m).
    pub ang: Vector3<f64>,
    /// Force (N).
    pub lin: Vector3<f64>,
}

impl Motion {
    pub const ZERO: Motion = Motion {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline(always)]
    pub fn new(ang: Vector3<f64>, lin: Vector3<f64>) -> Self {
        Self { ang, lin }
    }

    /// Motion cross product `self × m` (Featherstone's crm).
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            ang: self.ang.cross(&m.ang),
            lin: self.ang.cross(&m.lin) + self.lin.cross(&m.ang),
        }
    }

    /// Force cross product `self ×* f` (Featherstone's crf).
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            ang: self.ang.cross(&f.ang) + self.lin.cross(&f.lin),
            lin: self.ang.cross(&f.lin),
        }
    }

    /// Power pairing `self · f`.
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.ang.dot(&f.ang) + self.lin.dot(&f.lin)
    }

    #[inline(always)]
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    #[inline(always)]
    fn add(self, o: Motion) -> Motion {
        Motion {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

impl std::ops::Sub for Motion {
    type Output = Motion;
    #[inline(always)]
    fn sub(self, o: Motion) -> Motion {
        Motion {
            ang: self.ang - o.ang,
            lin: self.lin - o.lin,
        }
    }
}

impl Force {
    pub const ZERO: Force = Force {
        ang: Vector3::new(0.0, 0.0, 0.0),
        lin: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline(always)]
    pub fn new(ang: Vector3<f64>, lin: Vector3<f64>) -> Self {
        Self { ang, lin }
    }

    #[inline(always)]
    pub fn scale(&self, s: f64) -> Force {
        Force {
            ang: self.ang * s,
            lin: self.lin * s,
        }
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    #[inline(always)]
    fn add(self, o: Force) -> Force {
        Force {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    #[inline(always)]
    fn sub(self, o: Force) -> Force {
        Force {
            ang: self.ang - o.ang,
            lin: self.lin - o.lin,
        }
    }
}

impl std::ops::AddAssign for Force {
    #[inline(always)]
    fn add_assign(&mut self, o: Force) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

/// Rigid transform `a_X_b`: the pose of frame b expressed in frame a.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotation taking b-coordinates to a-coordinates.
    pub rot: Matrix3<f64>,
    /// Position of b's origin in a-coordinates.
    pub trans: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

#[inline]
fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        rot: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        trans: Vector3::new(0.0, 0.0, 0.0),
    };

    #[inline(always)]
    pub fn new(rot: Matrix3<f64>, trans: Vector3<f64>) -> Self {
        Self { rot, trans }
    }

    pub fn from_translation(trans: Vector3<f64>) -> Self {
        Self {
            rot: Matrix3::identity(),
            trans,
        }
    }

    /// URDF convention: fixed-axis roll, pitch, yaw, i.e. `R = Rz(yaw)·Ry(pitch)·Rx(roll)`.
    pub fn from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self {
            rot: rotation_rpy(rpy),
            trans: Vector3::new(xyz[0], xyz[1], xyz[2]),
        }
    }

    /// `a_X_b · b_X_c = a_X_c`.
    #[inline(always)]
    pub fn compose(&self, b_x_c: &Transform) -> Transform {
        Transform {
            rot: self.rot * b_x_c.rot,
            trans: self.rot * b_x_c.trans + self.trans,
        }
    }

    /// `b_X_a` from `a_X_b`.
    #[inline(always)]
    pub fn inverse(&self) -> Transform {
        let rt = self.rot.transpose();
        Transform {
            rot: rt,
            trans: -(rt * self.trans),
        }
    }

    /// Maps a point given in b-coordinates to a-coordinates.
    #[inline(always)]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rot * p + self.trans
    }

    /// Motion in b-coordinates → a-coordinates.
    #[inline(always)]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion {
            ang,
            lin: self.rot * m.lin + self.trans.cross(&ang),
        }
    }

    /// Motion in a-coordinates → b-coordinates.
    #[inline(always)]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        let rt = self.rot.transpose();
        Motion {
            ang: rt * m.ang,
            lin: rt * (m.lin - self.trans.cross(&m.ang)),
        }
    }

    /// Force in b-coordinates → a-coordinates.
    #[inline(always)]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force {
            ang: self.rot * f.ang + self.trans.cross(&lin),
            lin,
        }
    }

    /// Force in a-coordinates → b-coordinates.
    #[inline(always)]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        let rt = self.rot.transpose();
        Force {
            ang: rt * (f.ang - self.trans.cross(&f.lin)),
            lin: rt * f.lin,
        }
    }

    /// Spatial inertia given in b-coordinates → a-coordinates.
    ///
    /// `I' = R I Rᵀ − ([Rh]×[p]× + [p]×[Rh]×) − m [p]×²`; with `[a]×[b]× = b aᵀ − (a·b) 1` and
    /// `g = Rh + ½ m p` the shift is `2 (p·g) 1 − (p gᵀ + g pᵀ)`. Only the six distinct entries
    /// of the symmetric results are computed (this runs once per body in CRBA). Always inlined:
    /// returned through memory, the result was copied with loads that stall on its stores.
    #[inline(always)]
    pub fn act_inertia(&self, inertia: &Inertia) -> Inertia {
        let r = &self.rot;
        let i = &inertia.rot_inertia;
        let m = inertia.mass;
        let p = &self.trans;
        let h = &inertia.first_moment;
        // rows of R
        let (r00, r01, r02) = (r[(0, 0)], r[(0, 1)], r[(0, 2)]);
        let (r10, r11, r12) = (r[(1, 0)], r[(1, 1)], r[(1, 2)]);
        let (r20, r21, r22) = (r[(2, 0)], r[(2, 1)], r[(2, 2)]);
        let (ixx, ixy, ixz) = (i[(0, 0)], i[(0, 1)], i[(0, 2)]);
        let (iyy, iyz, izz) = (i[(1, 1)], i[(1, 2)], i[(2, 2)]);
        // A = R I, row by row
        let a00 = r00 * ixx + r01 * ixy + r02 * ixz;
        let a01 = r00 * ixy + r01 * iyy + r02 * iyz;
        let a02 = r00 * ixz + r01 * iyz + r02 * izz;
        let a10 = r10 * ixx + r11 * ixy + r12 * ixz;
        let a11 = r10 * ixy + r11 * iyy + r12 * iyz;
        let a12 = r10 * ixz + r11 * iyz + r12 * izz;
        let a20 = r20 * ixx + r21 * ixy + r22 * ixz;
        let a21 = r20 * ixy + r21 * iyy + r22 * iyz;
        let a22 = r20 * ixz + r21 * iyz + r22 * izz;
        let rhx = r00 * h.x + r01 * h.y + r02 * h.z;
        let rhy = r10 * h.x + r11 * h.y + r12 * h.z;
        let rhz = r20 * h.x + r21 * h.y + r22 * h.z;
        let hm = 0.5 * m;
        let (gx, gy, gz) = (rhx + hm * p.x, rhy + hm * p.y, rhz + hm * p.z);
        let d = 2.0 * (p.x * gx + p.y * gy + p.z * gz);
        let xx = a00 * r00 + a01 * r01 + a02 * r02 + d - 2.0 * p.x * gx;
        let yy = a10 * r10 + a11 * r11 + a12 * r12 + d - 2.0 * p.y * gy;
        let zz = a20 * r20 + a21 * r21 + a22 * r22 + d - 2.0 * p.z * gz;
        let xy = a00 * r10 + a01 * r11 + a02 * r12 - (p.x * gy + gx * p.y);
        let xz = a00 * r20 + a01 * r21 + a02 * r22 - (p.x * gz + gx * p.z);
        let yz = a10 * r20 + a11 * r21 + a12 * r22 - (p.y * gz + gy * p.z);
        Inertia {
            mass: m,
            first_moment: Vector3::new(rhx + m * p.x, rhy + m * p.y, rhz + m * p.z),
            rot_inertia: Matrix3::new(xx, xy, xz, xy, yy, yz, xz, yz, zz),
        }
    }
}

/// `Rz(yaw)·Ry(pitch)·Rx(roll)`, the URDF `rpy` convention.
pub fn rotation_rpy(rpy: [f64; 3]) -> Matrix3<f64> {
    let (sr, cr) = rpy[0].sin_cos();
    let (sp, cp) = rpy[1].sin_cos();
    let (sy, cy) = rpy[2].sin_cos();
    Matrix3::new(
        cy * cp,
        cy * sp * sr - sy * cr,
        cy * sp * cr + sy * sr,
        sy * cp,
        sy * sp * sr + cy * cr,
        sy * sp * cr - cy * sr,
        -sp,
        cp * sr,
        cp * cr,
    )
}

/// Rotation by `angle` about the unit vector `axis` (Rodrigues).
#[inline]
pub fn rotation_axis_angle(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = skew(axis);
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

/// Spatial inertia of a rigid body about a frame's origin, linear in the inertial parameters.
///
/// Parameter order (the documented order, `docs/conventions.md`):
/// `[m, m·cx, m·cy, m·cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]` with the rotational inertia taken about
/// the frame origin (not the centre of mass).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass m (kg).
    pub mass: f64,
    /// First moment of mass h = m·c (kg·m), c the centre of mass in this frame.
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame origin (kg·m²), symmetric.
    pub rot_inertia: Matrix3<f64>,
}

/// Number of inertial parameters per body.
pub const PARAMS_PER_BODY: usize = 10;

impl Default for Inertia {
    fn default() -> Self {
        Self::ZERO
    }
}

impl Inertia {
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        first_moment: Vector3::new(0.0, 0.0, 0.0),
        rot_inertia: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From mass, centre of mass and rotational inertia about the centre of mass, all in the
    /// frame's coordinates.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_about_com: Matrix3<f64>) -> Self {
        let cx = skew(&com);
        Self {
            mass,
            first_moment: com * mass,
            rot_inertia: inertia_about_com - cx * cx * mass,
        }
    }

    /// Centre of mass, `None` for a massless body.
    pub fn com(&self) -> Option<Vector3<f64>> {
        (self.mass > 0.0).then(|| self.first_moment / self.mass)
    }

    /// Rotational inertia about the centre of mass (zero matrix for a massless body).
    pub fn inertia_about_com(&self) -> Matrix3<f64> {
        match self.com() {
            Some(c) => {
                let cx = skew(&c);
                self.rot_inertia + cx * cx * self.mass
            }
            None => self.rot_inertia,
        }
    }

    /// `I·m` as a force.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force {
            ang: self.rot_inertia * m.ang + self.first_moment.cross(&m.lin),
            lin: m.lin * self.mass + m.ang.cross(&self.first_moment),
        }
    }

    /// The 10 inertial parameters in the documented order.
    pub fn to_parameters(&self) -> [f64; PARAMS_PER_BODY] {
        let h = &self.first_moment;
        let i = &self.rot_inertia;
        [
            self.mass,
            h.x,
            h.y,
            h.z,
            i[(0, 0)],
            i[(0, 1)],
            i[(1, 1)],
            i[(0, 2)],
            i[(1, 2)],
            i[(2, 2)],
        ]
    }

    /// Inverse of [`Inertia::to_parameters`].
    pub fn from_parameters(p: &[f64; PARAMS_PER_BODY]) -> Self {
        Self {
            mass: p[0],
            first_moment: Vector3::new(p[1], p[2], p[3]),
            rot_inertia: Matrix3::new(p[4], p[5], p[7], p[5], p[6], p[8], p[7], p[8], p[9]),
        }
    }

    /// Names of the 10 parameters, in order.
    pub const PARAMETER_NAMES: [&'static str; PARAMS_PER_BODY] = [
        "m", "mcx", "mcy", "mcz", "Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz",
    ];
}

impl std::ops::Add for Inertia {
    type Output = Inertia;
    fn add(self, o: Inertia) -> Inertia {
        Inertia {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            rot_inertia: self.rot_inertia + o.rot_inertia,
        }
    }
}

impl std::ops::AddAssign for Inertia {
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rot_inertia += o.rot_inertia;
    }
}

/// The 6×10 matrix `K(x)` with `I·x = K(x)·π` for the parameter order of [`Inertia`].
/// Rows: moment (3) then force (3).
#[inline]
pub fn inertia_regressor(x: &Motion) -> nalgebra::SMatrix<f64, 6, 10> {
    let (w, v) = (&x.ang, &x.lin);
    let mut k = nalgebra::SMatrix::<f64, 6, 10>::zeros();
    // moment = I_o ω + h × v
    k[(0, 2)] = v.z;
    k[(0, 3)] = -v.y;
    k[(1, 1)] = -v.z;
    k[(1, 3)] = v.x;
    k[(2, 1)] = v.y;
    k[(2, 2)] = -v.x;
    k[(0, 4)] = w.x;
    k[(0, 5)] = w.y;
    k[(0, 7)] = w.z;
    k[(1, 5)] = w.x;
    k[(1, 6)] = w.y;
    k[(1, 8)] = w.z;
    k[(2, 7)] = w.x;
    k[(2, 8)] = w.y;
    k[(2, 9)] = w.z;
    // force = m v + ω × h
    k[(3, 0)] = v.x;
    k[(4, 0)] = v.y;
    k[(5, 0)] = v.z;
    k[(3, 2)] = -w.z;
    k[(3, 3)] = w.y;
    k[(4, 1)] = w.z;
    k[(4, 3)] = -w.x;
    k[(5, 1)] = -w.y;
    k[(5, 2)] = w.x;
    k
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn sample_transform() -> Transform {
        Transform::from_xyz_rpy([0.3, -0.2, 0.7], [0.4, -1.1, 2.0])
    }

    fn sample_inertia() -> Inertia {
        Inertia::from_com(
            2.5,
            Vector3::new(0.1, -0.3, 0.2),
            Matrix3::new(0.4, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.25),
        )
    }

    #[test]
    fn power_is_frame_invariant() {
        let x = sample_transform();
        let m = Motion::new(Vector3::new(1.0, 2.0, -0.5), Vector3::new(0.3, -0.7, 1.1));
        let f = Force::new(Vector3::new(-0.2, 0.9, 0.4), Vector3::new(1.5, -0.1, 0.6));
        assert_relative_eq!(
            m.dot(&f),
            x.act_motion(&m).dot(&x.act_force(&f)),
            epsilon = 1e-12
        );
    }

    #[test]
    fn inverse_actions_undo_actions() {
        let x = sample_transform();
        let m = Motion::new(Vector3::new(1.0, 2.0, -0.5), Vector3::new(0.3, -0.7, 1.1));
        let back = x.inv_act_motion(&x.act_motion(&m));
        assert_relative_eq!(back.ang, m.ang, epsilon = 1e-12);
        assert_relative_eq!(back.lin, m.lin, epsilon = 1e-12);
        let f = Force::new(Vector3::new(-0.2, 0.9, 0.4), Vector3::new(1.5, -0.1, 0.6));
        let back = x.inv_act_force(&x.act_force(&f));
        assert_relative_eq!(back.ang, f.ang, epsilon = 1e-12);
        assert_relative_eq!(back.lin, f.lin, epsilon = 1e-12);
        let id = x.compose(&x.inverse());
        assert_relative_eq!(id.rot, Matrix3::identity(), epsilon = 1e-12);
        assert_relative_eq!(id.trans, Vector3::zeros(), epsilon = 1e-12);
    }

    #[test]
    fn inertia_transform_commutes_with_action() {
        // (aXb* I bXa) (aXb m) = aXb* (I m)
        let x = sample_transform();
        let inertia = sample_inertia();
        let m = Motion::new(Vector3::new(0.5, -1.0, 0.2), Vector3::new(-0.4, 0.8, 1.3));
        let lhs = x.act_inertia(&inertia).mul_motion(&x.act_motion(&m));
        let rhs = x.act_force(&inertia.mul_motion(&m));
        assert_relative_eq!(lhs.ang, rhs.ang, epsilon = 1e-12);
        assert_relative_eq!(lhs.lin, rhs.lin, epsilon = 1e-12);
    }

    #[test]
    fn inertia_regressor_matches_product() {
        let inertia = sample_inertia();
        let m = Motion::new(Vector3::new(0.5, -1.0, 0.2), Vector3::new(-0.4, 0.8, 1.3));
        let f = inertia.mul_motion(&m);
        let p = nalgebra::SVector::<f64, 10>::from(inertia.to_parameters());
        let kf = inertia_regressor(&m) * p;
        assert_relative_eq!(kf.fixed_rows::<3>(0).into_owned(), f.ang, epsilon = 1e-12);
        assert_relative_eq!(kf.fixed_rows::<3>(3).into_owned(), f.lin, epsilon = 1e-12);
        let back = Inertia::from_parameters(&inertia.to_parameters());
        assert_relative_eq!(back.rot_inertia, inertia.rot_inertia, epsilon = 1e-15);
    }

    #[test]
    fn com_round_trip() {
        let inertia = sample_inertia();
        assert_relative_eq!(
            inertia.com().unwrap_or_default(),
            Vector3::new(0.1, -0.3, 0.2),
            epsilon = 1e-14
        );
        assert_relative_eq!(
            inertia.inertia_about_com(),
            Matrix3::new(0.4, 0.01, -0.02, 0.01, 0.3, 0.03, -0.02, 0.03, 0.25),
            epsilon = 1e-14
        );
    }

    #[test]
    fn rpy_matches_axis_angle_products() {
        let rpy = [0.4, -1.1, 2.0];
        let rx = rotation_axis_angle(&Vector3::x(), rpy[0]);
        let ry = rotation_axis_angle(&Vector3::y(), rpy[1]);
        let rz = rotation_axis_angle(&Vector3::z(), rpy[2]);
        assert_relative_eq!(rotation_rpy(rpy), rz * ry * rx, epsilon = 1e-14);
    }
}
