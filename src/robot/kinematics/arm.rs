use crate::geom::{Frame, Mat3, Vec3};
use std::f64::consts::{PI, TAU};

/// Joint angles of a 6-axis arm (rad), base to wrist 3.
pub type Joints = [f64; 6];

/// Standard Denavit–Hartenberg parameters of one joint (m, rad):
/// T = Rz(θ)·Tz(d)·Tx(a)·Rx(α).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dh {
    pub a: f64,
    pub d: f64,
    pub alpha: f64,
    sin_alpha: f64,
    cos_alpha: f64,
}

impl Dh {
    pub fn new(a: f64, d: f64, alpha: f64) -> Self {
        // α is ±π/2 or 0 on a UR: exact zeros keep the frames exactly orthonormal.
        let round = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
        Dh {
            a,
            d,
            alpha,
            sin_alpha: round(alpha.sin()),
            cos_alpha: round(alpha.cos()),
        }
    }

    /// The joint's transform at angle `theta`.
    #[inline]
    pub fn transform(&self, theta: f64) -> Frame {
        let (s, c) = theta.sin_cos();
        let (sa, ca) = (self.sin_alpha, self.cos_alpha);
        Frame {
            rot: Mat3::from_cols(
                Vec3::new(c, s, 0.0),
                Vec3::new(-s * ca, c * ca, sa),
                Vec3::new(s * sa, -c * sa, ca),
            ),
            pos: Vec3::new(self.a * c, self.a * s, self.d),
        }
    }
}

/// Position (rad), velocity (rad/s) and acceleration (rad/s²) limits per joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointLimits {
    pub lower: Joints,
    pub upper: Joints,
    pub velocity: Joints,
    pub acceleration: Joints,
}

impl JointLimits {
    pub fn contains(&self, q: &Joints) -> bool {
        (0..6).all(|i| q[i] >= self.lower[i] && q[i] <= self.upper[i])
    }
}

/// A UR-type 6R arm: joints 2–4 parallel, wrist offsets d4, d5, d6.
#[derive(Clone, Debug, PartialEq)]
pub struct Arm {
    pub name: &'static str,
    pub dh: [Dh; 6],
    pub limits: JointLimits,
    /// Reach from the shoulder axis to the wrist, for reports (m).
    pub reach: f64,
    pub capsules: Vec<super::geometry::LinkCapsule>,
}

/// `[d1, a2, a3, d4, d5, d6]` as Universal Robots publish them (m).
fn ur(name: &'static str, [d1, a2, a3, d4, d5, d6]: [f64; 6], reach: f64) -> Arm {
    let h = PI / 2.0;
    Arm {
        name,
        dh: [
            Dh::new(0.0, d1, h),
            Dh::new(a2, 0.0, 0.0),
            Dh::new(a3, 0.0, 0.0),
            Dh::new(0.0, d4, h),
            Dh::new(0.0, d5, -h),
            Dh::new(0.0, d6, 0.0),
        ],
        limits: JointLimits {
            // ±2π on every joint but the elbow, whose ±π (as in the ROS model) keeps the
            // forearm out of the upper arm.
            lower: [-TAU, -TAU, -PI, -TAU, -TAU, -TAU],
            upper: [TAU, TAU, PI, TAU, TAU, TAU],
            velocity: [PI, PI, PI, TAU, TAU, TAU],
            // URScript's movej default; UR does not publish joint acceleration limits.
            acceleration: [1.4; 6],
        },
        reach,
        capsules: super::geometry::ur_capsules(d1, a2, a3, d4, d5, d6, a2 / -0.24355),
    }
}

impl Arm {
    /// UR3e, Universal Robots' published DH parameters.
    pub fn ur3e() -> Arm {
        ur(
            "UR3e",
            [0.15185, -0.24355, -0.2132, 0.13105, 0.08535, 0.0921],
            0.500,
        )
    }
    /// UR5e, Universal Robots' published DH parameters.
    pub fn ur5e() -> Arm {
        ur(
            "UR5e",
            [0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996],
            0.850,
        )
    }
    /// UR10e, Universal Robots' published DH parameters.
    pub fn ur10e() -> Arm {
        ur(
            "UR10e",
            [0.1807, -0.6127, -0.57155, 0.17415, 0.11985, 0.11655],
            1.300,
        )
    }

    pub fn by_name(name: &str) -> Option<Arm> {
        match name.to_ascii_lowercase().as_str() {
            "ur3e" => Some(Arm::ur3e()),
            "ur5e" => Some(Arm::ur5e()),
            "ur10e" => Some(Arm::ur10e()),
            _ => None,
        }
    }

    /// Frames of links 1..6 in the base frame (index 5 is the flange).
    pub fn link_frames(&self, q: &Joints) -> [Frame; 6] {
        let mut out = [Frame::IDENTITY; 6];
        let mut f = Frame::IDENTITY;
        for i in 0..6 {
            f = f.then(&self.dh[i].transform(q[i]));
            out[i] = f;
        }
        out
    }

    /// The flange frame in the base frame.
    pub fn fk(&self, q: &Joints) -> Frame {
        self.link_frames(q)[5]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ur3e_flange_at_zero() {
        let f = Arm::ur3e().fk(&[0.0; 6]);
        let expected = Vec3::new(-0.45675, -0.22315, 0.06650);
        assert!(f.pos.distance(expected) < 1e-12, "{:?}", f.pos);
    }

    /// An independent product of the textbook 4×4 DH matrices.
    fn dh_product(arm: &Arm, q: &Joints) -> [[f64; 4]; 4] {
        let mul = |a: [[f64; 4]; 4], b: [[f64; 4]; 4]| {
            let mut c = [[0.0; 4]; 4];
            for i in 0..4 {
                for j in 0..4 {
                    c[i][j] = (0..4).map(|k| a[i][k] * b[k][j]).sum();
                }
            }
            c
        };
        let mut t = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ];
        for (i, p) in arm.dh.iter().enumerate() {
            let (ct, st) = (q[i].cos(), q[i].sin());
            let (ca, sa) = (p.alpha.cos(), p.alpha.sin());
            let m = [
                [ct, -st * ca, st * sa, p.a * ct],
                [st, ct * ca, -ct * sa, p.a * st],
                [0.0, sa, ca, p.d],
                [0.0, 0.0, 0.0, 1.0],
            ];
            t = mul(t, m);
        }
        t
    }

    #[test]
    fn fk_equals_the_textbook_dh_product() {
        for arm in [Arm::ur3e(), Arm::ur5e(), Arm::ur10e()] {
            for k in 0..50 {
                let q: Joints =
                    std::array::from_fn(|i| ((k * 7 + i * 13) as f64 * 0.37).sin() * 3.0);
                let f = arm.fk(&q);
                let m = dh_product(&arm, &q);
                for (r, row) in m.iter().take(3).enumerate() {
                    assert!((f.pos[r] - row[3]).abs() < 1e-12);
                    for (c, value) in row.iter().take(3).enumerate() {
                        assert!((f.rot.col(c)[r] - value).abs() < 1e-12);
                    }
                }
            }
        }
    }
}
