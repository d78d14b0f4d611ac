//! Poses as a Universal Robots teach pendant shows them: the TCP's position in the
//! robot's base frame and its orientation as a rotation vector (axis × angle, the angle
//! in [0, π]). UR's published DH parameters put the base frame where the controller's
//! Base feature is, so the DH forward kinematics followed by the TCP offset is the pose
//! the pendant reads.

use crate::geom::{Frame, Mat3, Vec3};
use glamx::DQuat;

/// x, y, z (m) and rx, ry, rz (rad) of `frame`.
pub fn pose_of(frame: &Frame) -> [f64; 6] {
    let r = rotation_vector(&frame.rot);
    [frame.pos.x, frame.pos.y, frame.pos.z, r.x, r.y, r.z]
}

/// The frame of a pendant pose [x, y, z (m), rx, ry, rz (rad)].
pub fn frame_of(pose: [f64; 6]) -> Frame {
    let r = Vec3::new(pose[3], pose[4], pose[5]);
    let angle = r.length();
    let rot = if angle < 1e-300 {
        Mat3::IDENTITY
    } else {
        crate::geom::rotation(r / angle, angle)
    };
    Frame::new(rot, Vec3::new(pose[0], pose[1], pose[2]))
}

/// The rotation vector of `rot`: its axis scaled by its angle, the angle in [0, π].
pub fn rotation_vector(rot: &Mat3) -> Vec3 {
    let q = DQuat::from_mat3(rot).normalize();
    // q and −q are the same rotation: the one with w ≥ 0 turns by at most π.
    let q = if q.w < 0.0 { -q } else { q };
    let s = Vec3::new(q.x, q.y, q.z);
    let sin_half = s.length();
    if sin_half < 1e-300 {
        return Vec3::ZERO;
    }
    let angle = 2.0 * sin_half.atan2(q.w);
    s / sin_half * angle
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_vectors_round_trip_and_match_rodrigues() {
        for k in 0..200 {
            let t = k as f64;
            let axis =
                Vec3::new((0.7 * t).sin(), (1.3 * t).cos(), (0.37 * t).sin() + 0.1).normalize();
            let angle = std::f64::consts::PI * (k as f64 / 200.0);
            let v = axis * angle;
            let f = frame_of([0.1, -0.2, 0.3, v.x, v.y, v.z]);
            // Rodrigues' formula, written out: R·p = p cos θ + (k × p) sin θ + k (k·p)(1 − cos θ).
            let p = Vec3::new(0.3, -0.5, 0.8);
            let want = p * angle.cos()
                + axis.cross(p) * angle.sin()
                + axis * axis.dot(p) * (1.0 - angle.cos());
            assert!((f.rot * p - want).length() < 1e-12, "{k}");
            let back = pose_of(&f);
            assert!(
                (Vec3::new(back[3], back[4], back[5]) - v).length() < 1e-9,
                "{k}: {back:?} vs {v:?}"
            );
            assert_eq!(&back[..3], &[0.1, -0.2, 0.3]);
        }
        assert_eq!(rotation_vector(&Mat3::IDENTITY), Vec3::ZERO);
    }
}
