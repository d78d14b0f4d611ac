//! Posed convex shapes for moving bodies (robot links, gripper, held wire) and their
//! boolean tests: capsule pairs in closed form, everything else through parry.

use super::{Obstacle, Solid};
use crate::geom::{Frame, Mat3, Vec3, segment_segment_distance2};
use parry3d_f64::glamx::{DPose3, DQuat};
use parry3d_f64::query::intersection_test;
use parry3d_f64::shape::{Capsule, Cuboid, Cylinder};

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Capsule {
        a: Vec3,
        b: Vec3,
        radius: f64,
    },
    /// A box with half extents `half` in the frame `pose`.
    Box {
        pose: Frame,
        half: Vec3,
    },
    /// A cylinder along `pose`'s z axis, `half_height` either side of its origin.
    Cylinder {
        pose: Frame,
        radius: f64,
        half_height: f64,
    },
}

fn to_pose(f: &Frame) -> DPose3 {
    DPose3::from_parts(f.pos, DQuat::from_mat3(&f.rot))
}

/// parry's cylinders stand on y; this turns y onto z.
fn y_to_z() -> Mat3 {
    Mat3::from_rotation_x(std::f64::consts::FRAC_PI_2)
}

impl Shape {
    /// This shape placed by `f` (its coordinates are in `f`'s frame).
    pub fn placed(&self, f: &Frame) -> Shape {
        match *self {
            Shape::Capsule { a, b, radius } => Shape::Capsule {
                a: f.point(a),
                b: f.point(b),
                radius,
            },
            Shape::Box { pose, half } => Shape::Box {
                pose: f.then(&pose),
                half,
            },
            Shape::Cylinder {
                pose,
                radius,
                half_height,
            } => Shape::Cylinder {
                pose: f.then(&pose),
                radius,
                half_height,
            },
        }
    }

    /// Axis-aligned bounds (conservative for rotated boxes and cylinders).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        match *self {
            Shape::Capsule { a, b, radius } => (
                a.min(b) - Vec3::splat(radius),
                a.max(b) + Vec3::splat(radius),
            ),
            Shape::Box { pose, half } => {
                let r = pose.rot;
                let ext =
                    r.x_axis.abs() * half.x + r.y_axis.abs() * half.y + r.z_axis.abs() * half.z;
                (pose.pos - ext, pose.pos + ext)
            }
            Shape::Cylinder {
                pose,
                radius,
                half_height,
            } => {
                let z = pose.z();
                let ext = z.abs() * half_height
                    + Vec3::new(
                        (1.0 - z.x * z.x).max(0.0).sqrt(),
                        (1.0 - z.y * z.y).max(0.0).sqrt(),
                        (1.0 - z.z * z.z).max(0.0).sqrt(),
                    ) * radius;
                (pose.pos - ext, pose.pos + ext)
            }
        }
    }

    /// Lowest height of the shape.
    pub fn lowest(&self) -> f64 {
        self.bounds().0.z
    }

    fn parry(&self) -> (DPose3, Box<dyn parry3d_f64::shape::Shape>) {
        match *self {
            Shape::Capsule { a, b, radius } => {
                (DPose3::IDENTITY, Box::new(Capsule::new(a, b, radius)))
            }
            Shape::Box { pose, half } => (to_pose(&pose), Box::new(Cuboid::new(half))),
            Shape::Cylinder {
                pose,
                radius,
                half_height,
            } => (
                to_pose(&Frame::new(pose.rot * y_to_z(), pose.pos)),
                Box::new(Cylinder::new(half_height, radius)),
            ),
        }
    }

    /// Whether the two shapes overlap.
    pub fn intersects(&self, other: &Shape) -> bool {
        let (alo, ahi) = self.bounds();
        let (blo, bhi) = other.bounds();
        if alo.cmpgt(bhi).any() || blo.cmpgt(ahi).any() {
            return false;
        }
        self.intersects_exact(other)
    }

    /// A capsule containing the shape: a cylinder's own axis and radius; a box's longest
    /// axis with the half diagonal of its cross-section.
    fn enclosing_capsule(&self) -> (Vec3, Vec3, f64) {
        match *self {
            Shape::Capsule { a, b, radius } => (a, b, radius),
            Shape::Cylinder {
                pose,
                radius,
                half_height,
            } => {
                let h = pose.z() * half_height;
                (pose.pos - h, pose.pos + h, radius)
            }
            Shape::Box { pose, half } => {
                let axes = [(pose.x(), half.x), (pose.y(), half.y), (pose.z(), half.z)];
                let long = (0..3)
                    .max_by(|&i, &j| axes[i].1.total_cmp(&axes[j].1))
                    .unwrap();
                let (axis, len) = axes[long];
                let cross: f64 = (0..3)
                    .filter(|&i| i != long)
                    .map(|i| axes[i].1 * axes[i].1)
                    .sum();
                (pose.pos - axis * len, pose.pos + axis * len, cross.sqrt())
            }
        }
    }

    /// The exact test, bounds not consulted. Enclosing capsules reject most pairs
    /// before parry's GJK is asked.
    fn intersects_exact(&self, other: &Shape) -> bool {
        let (a, b, r1) = self.enclosing_capsule();
        let (c, d, r2) = other.enclosing_capsule();
        if segment_segment_distance2(a, b, c, d) >= (r1 + r2).powi(2) {
            return false;
        }
        if let (
            Shape::Capsule { a, b, radius: r1 },
            Shape::Capsule {
                a: c,
                b: d,
                radius: r2,
            },
        ) = (self, other)
        {
            return segment_segment_distance2(*a, *b, *c, *d) < (r1 + r2).powi(2);
        }
        let (p1, s1) = self.parry();
        let (p2, s2) = other.parry();
        intersection_test(&p1, s1.as_ref(), &p2, s2.as_ref())
            .map(|i| i.intersecting)
            .unwrap_or(true)
    }

    /// Separation of the two shapes (m), 0 when they touch or overlap. For reports; the
    /// planners use the boolean tests.
    pub fn distance(&self, other: &Shape) -> f64 {
        if let (
            Shape::Capsule { a, b, radius: r1 },
            Shape::Capsule {
                a: c,
                b: d,
                radius: r2,
            },
        ) = (self, other)
        {
            return (segment_segment_distance2(*a, *b, *c, *d).sqrt() - r1 - r2).max(0.0);
        }
        let (p1, s1) = self.parry();
        let (p2, s2) = other.parry();
        parry3d_f64::query::distance(&p1, s1.as_ref(), &p2, s2.as_ref())
            .map(|d| d.distance)
            .unwrap_or(0.0)
    }

    /// Whether this shape meets a static obstacle.
    pub fn hits(&self, o: &Obstacle) -> bool {
        match &o.solid {
            Solid::Below { z } => self.lowest() < *z,
            _ => {
                if let Shape::Capsule { a, b, radius } = *self {
                    return o.hits_capsule(a, b, radius);
                }
                let (lo, hi) = self.bounds();
                if !o.overlaps_aabb(lo, hi) {
                    return false;
                }
                self.intersects(&Shape::from_obstacle(o))
            }
        }
    }

    /// A box or cylinder obstacle as a shape (the table has no finite shape).
    fn from_obstacle(o: &Obstacle) -> Shape {
        Shape::from_solid(&o.solid).expect("handled by Shape::hits")
    }

    /// An axis-aligned box or vertical cylinder as a posed shape; `None` for the
    /// table's half-space.
    pub fn from_solid(solid: &Solid) -> Option<Shape> {
        Some(match solid {
            Solid::Box { min, max } => Shape::Box {
                pose: Frame::from_translation((*min + *max) * 0.5),
                half: (*max - *min) * 0.5,
            },
            Solid::Cylinder {
                centre,
                radius,
                z_min,
                z_max,
            } => Shape::Cylinder {
                pose: Frame::from_translation(Vec3::new(
                    centre[0],
                    centre[1],
                    0.5 * (z_min + z_max),
                )),
                radius: *radius,
                half_height: 0.5 * (z_max - z_min),
            },
            Solid::Below { .. } => return None,
        })
    }
}

/// A shape with its bounds computed once, for tests repeated against many others.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounded {
    pub shape: Shape,
    pub lo: Vec3,
    pub hi: Vec3,
}

impl Bounded {
    pub fn new(shape: Shape) -> Self {
        let (lo, hi) = shape.bounds();
        Bounded { shape, lo, hi }
    }

    pub fn boxes_meet(&self, lo: Vec3, hi: Vec3) -> bool {
        !(self.lo.cmpgt(hi).any() || lo.cmpgt(self.hi).any())
    }

    pub fn intersects(&self, other: &Bounded) -> bool {
        self.boxes_meet(other.lo, other.hi) && self.shape.intersects_exact(&other.shape)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::rotation;

    #[test]
    fn rotated_box_and_cylinder() {
        let tilted = Frame::new(rotation(Vec3::Z, std::f64::consts::FRAC_PI_4), Vec3::ZERO);
        let b = Shape::Box {
            pose: tilted,
            half: Vec3::new(1.0, 0.1, 0.1),
        };
        // Along the box's diagonal long axis, then off it.
        let on = Shape::Capsule {
            a: Vec3::new(0.6, 0.6, -1.0),
            b: Vec3::new(0.6, 0.6, 1.0),
            radius: 0.01,
        };
        let off = Shape::Capsule {
            a: Vec3::new(0.6, -0.6, -1.0),
            b: Vec3::new(0.6, -0.6, 1.0),
            radius: 0.01,
        };
        assert!(b.intersects(&on));
        assert!(!b.intersects(&off));
        let cyl = Shape::Cylinder {
            pose: Frame::from_translation(Vec3::new(0.0, 0.0, 1.0)),
            radius: 0.5,
            half_height: 0.2,
        };
        assert!((cyl.lowest() - 0.8).abs() < 1e-12);
        let table = Obstacle::new(
            crate::collide::PartId::Table,
            "table",
            Solid::Below { z: 0.85 },
        );
        assert!(cyl.hits(&table));
        // Distances agree with the closed form: box face at x = 1 along the long axis.
        let probe = Shape::Capsule {
            a: Vec3::new(2.0, 2.0, -1.0),
            b: Vec3::new(2.0, 2.0, 1.0),
            radius: 0.1,
        };
        let expected = 2.0 * std::f64::consts::SQRT_2 - 1.0 - 0.1;
        assert!(
            (b.distance(&probe) - expected).abs() < 1e-6,
            "{}",
            b.distance(&probe)
        );
        let lying = cyl.placed(&Frame::from_rotation(rotation(
            Vec3::X,
            std::f64::consts::FRAC_PI_2,
        )));
        // Lying on its side about x, centred at (0, -1, 0): lowest point z = -0.5.
        assert!((lying.lowest() + 0.5).abs() < 1e-12);
    }
}
