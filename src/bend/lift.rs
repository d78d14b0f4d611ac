//! Realising a bend's rotation by lifting instead of twisting (paper §III-B: "using
//! both α and β is redundant … the planner determines which one to use").
//!
//! A twist turns the bend plane by α about the wire axis; a lift keeps the previous
//! bend's plane and tilts the wire by β, winding a helix. Both send the wire on in the
//! same direction d when the helix axis a = (0, sin β, cos β) (in the untwisted bend
//! frame, tangent y) makes the same angle with d as with y: `tan β = d_z / (1 − d_y)`,
//! i.e. `tan β = sin α · cot(θ/2)`; the winding angle θ_l is then the angle from y to d
//! about a. A small twist needs a much larger lift for sharp bends. What differs: the material beyond the bend arrives
//! rolled about its axis by some δ, and offset sideways by the helix. The roll is undone
//! exactly by turning every later bend's plane by −δ; the offset remains and is the
//! shape change this choice costs (reported by the forward model's deviation).

use super::{BendSet, forward_chain, wrap_angle};
use crate::geom::Vec3;
use crate::material::Springback;
use crate::{Error, Result};
use std::f64::consts::{FRAC_PI_2, PI};

/// The bend set with bend `i` made by lift instead of twist (β = 0 and α ≠ 0 before).
/// Later bends keep their planes and their straights' lengths.
///
/// The springback law applies to the winding angle: the lifted bend commands the
/// winding angle's compensation (`springback`), so the released helix keeps the
/// direction the twist would have given.
pub fn with_lift(
    set: &BendSet,
    i: usize,
    max_lift: f64,
    springback: &Springback,
) -> Result<BendSet> {
    let b = set.bends[i];
    if b.lift != 0.0 {
        return Err(Error::Bend {
            index: i,
            message: "is already lifted".into(),
        });
    }
    // A negative angle is the positive one in the plane turned by π.
    let (theta, alpha) = if b.angle < 0.0 {
        (-b.angle, b.rotation + std::f64::consts::PI)
    } else {
        (b.angle, b.rotation)
    };
    let d = Vec3::new(
        -theta.sin() * alpha.cos(),
        theta.cos(),
        theta.sin() * alpha.sin(),
    );
    let beta = d.z.atan2(1.0 - d.y);
    let beta = if beta > FRAC_PI_2 {
        beta - PI
    } else if beta < -FRAC_PI_2 {
        beta + PI
    } else {
        beta
    };
    if beta.abs() > max_lift {
        return Err(Error::Bend {
            index: i,
            message: format!(
                "would need a lift of {:.2}° to replace its {:.2}° rotation (limit {:.2}°)",
                beta.to_degrees(),
                alpha.to_degrees(),
                max_lift.to_degrees()
            ),
        });
    }
    let axis = Vec3::new(0.0, beta.sin(), beta.cos());
    let y_perp = Vec3::Y - axis * axis.dot(Vec3::Y);
    let d_perp = d - axis * axis.dot(d);
    let winding = y_perp.cross(d_perp).dot(axis).atan2(y_perp.dot(d_perp));
    if winding <= 0.0 {
        // The wire would have to wind the other way in the previous plane: that is a
        // different bend, not a lifted version of this one.
        return Err(Error::Bend {
            index: i,
            message: format!(
                "its {:.2}° rotation turns it away from the previous plane; it cannot be lifted",
                alpha.to_degrees()
            ),
        });
    }
    let mut out = set.clone();
    out.bends[i].rotation = 0.0;
    out.bends[i].lift = beta;
    out.bends[i].angle = winding;
    out.bends[i].commanded = springback
        .design(winding)
        .map_err(|message| Error::Bend { index: i, message })?
        .commanded;
    // Keep every later straight as long as it was.
    let shift = out.arc_length(i) - set.arc_length(i);
    for later in &mut out.bends[i + 1..] {
        later.s += shift;
    }
    out.stock_length += shift;

    // Undo the roll: compare the material frames just after the bend.
    let after_old = forward_chain(set).frame_at(set.arc_end(i));
    let after_new = forward_chain(&out).frame_at(out.arc_end(i));
    debug_assert!(after_old.y().distance(after_new.y()) < 1e-9);
    let t = after_old.y();
    let delta = after_old
        .z()
        .cross(after_new.z())
        .dot(t)
        .atan2(after_old.z().dot(after_new.z()));
    if let Some(next) = out.bends.get_mut(i + 1) {
        next.rotation = wrap_angle(set.bends[i + 1].rotation + alpha - delta);
    }
    Ok(out)
}

/// What [`lift_where_possible`] did with one rotated bend.
#[derive(Clone, Debug, PartialEq)]
pub enum LiftNote {
    /// Made in the previous bend's plane, lifted by `lift` (rad), where it was rotated
    /// by `rotation` (rad); the winding angle is now `angle` (rad).
    Lifted {
        bend: usize,
        lift: f64,
        rotation: f64,
        angle: f64,
    },
    /// Still made by twisting, and why.
    Twisted { bend: usize, why: String },
}

impl std::fmt::Display for LiftNote {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LiftNote::Lifted {
                bend,
                lift,
                rotation,
                angle,
            } => write!(
                f,
                "bend {} made in the previous plane, lifted {:.3}° (was rotated {:.3}°), winding {:.3}°",
                bend + 1,
                lift.to_degrees(),
                rotation.to_degrees(),
                angle.to_degrees()
            ),
            LiftNote::Twisted { bend, why } => {
                write!(f, "bend {}: {why}; twisted instead", bend + 1)
            }
        }
    }
}

/// The bend set with every rotation that can be lifted within `max_lift` (rad) made by
/// lift, from the held end on (each lift turns the next bend's plane), and what was done
/// to each rotated bend. Bends already lifted, or not rotated, are left alone.
pub fn lift_where_possible(
    mut set: BendSet,
    max_lift: f64,
    springback: &Springback,
) -> (BendSet, Vec<LiftNote>) {
    let mut notes = Vec::new();
    for i in 0..set.bends.len() {
        let b = set.bends[i];
        if b.rotation == 0.0 || b.lift != 0.0 {
            continue;
        }
        match with_lift(&set, i, max_lift, springback) {
            Ok(lifted) => {
                notes.push(LiftNote::Lifted {
                    bend: i,
                    lift: lifted.bends[i].lift,
                    rotation: b.rotation,
                    angle: lifted.bends[i].angle,
                });
                set = lifted;
            }
            Err(e) => notes.push(LiftNote::Twisted {
                bend: i,
                why: match e {
                    Error::Bend { message, .. } => message,
                    other => other.to_string(),
                },
            }),
        }
    }
    (set, notes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bend::{Bend, twisted_frame};

    fn set() -> BendSet {
        let b = |s: f64, angle: f64, rotation: f64| Bend {
            s,
            angle,
            rotation,
            lift: 0.0,
            commanded: angle,
        };
        BendSet::new(
            &crate::bend::test_params(),
            0.3,
            vec![
                b(0.12, 0.9, 0.0),
                b(0.16, 0.7, 0.12),
                b(0.2, 1.1, -0.5),
                b(0.25, 0.5, 2.0),
            ],
        )
    }

    #[test]
    fn lifting_keeps_every_later_direction_and_plane() {
        let old = set();
        let new = with_lift(&old, 1, 0.4, &Springback::default()).unwrap();
        // tan β = sin α · cot(θ/2).
        let expected = (0.12f64.sin() / (0.35f64).tan()).atan();
        assert!((new.bends[1].lift - expected).abs() < 1e-12);
        assert!(new.bends[1].lift.abs() > 0.05 && new.bends[1].rotation == 0.0);
        let (a, b) = (forward_chain(&old), forward_chain(&new));
        // Every later straight runs the same way, and every later bend is made in the
        // same plane (its twisted frame matches), though the material arrives rolled.
        let (ca, cb) = (old.cumulative_rotations(), new.cumulative_rotations());
        for k in 1..old.bends.len() {
            let ta = a.frame_at(old.arc_end(k) + 1e-3).y();
            let tb = b.frame_at(new.arc_end(k) + 1e-3).y();
            assert!(ta.distance(tb) < 1e-9, "direction after bend {k}");
        }
        for k in 2..old.bends.len() {
            let wa = twisted_frame(&a.frame_at(old.bends[k].s), ca[k], old.bends[k].angle);
            let wb = twisted_frame(&b.frame_at(new.bends[k].s), cb[k], new.bends[k].angle);
            assert!(
                (wa.rot - wb.rot).abs_diff_eq(crate::geom::Mat3::ZERO, 1e-9),
                "plane of bend {k}"
            );
        }
        // The free ends differ only by the helix's sideways offset: small, not zero.
        let offset = a
            .point_at(old.stock_length)
            .distance(b.point_at(new.stock_length));
        assert!(offset > 1e-5 && offset < 3e-3, "{offset}");
        // Straights keep their lengths.
        for k in 1..old.bends.len() {
            assert!((old.straight_before(k) - new.straight_before(k)).abs() < 1e-12);
        }
    }

    #[test]
    fn a_large_rotation_cannot_be_lifted() {
        let e = with_lift(&set(), 1, 0.2, &Springback::default())
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("bend 2: would need a lift of 18.16°"), "{e}");
        let e = with_lift(&set(), 3, 1.5, &Springback::default())
            .unwrap_err()
            .to_string();
        assert!(e.contains("cannot be lifted"), "{e}");
    }
}
