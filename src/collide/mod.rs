//! Boolean collision tests between wire capsules and solids (boxes, vertical
//! cylinders, the table's half-space), backed by parry3d-f64 with AABB rejection
//! first: most capsules are far from most solids, so the exact test rarely runs.

mod part;
mod shape;

pub use part::PartId;
pub use shape::{Bounded, Shape};

use crate::geom::Vec3;
use parry3d_f64::glamx::{DPose3, DQuat};
use parry3d_f64::query::intersection_test;
use parry3d_f64::shape::{Capsule, Cuboid, Cylinder};

#[derive(Clone, Debug, PartialEq)]
pub enum Solid {
    /// Axis-aligned box.
    Box { min: Vec3, max: Vec3 },
    /// Cylinder with a vertical (z) axis through (x, y).
    Cylinder {
        centre: [f64; 2],
        radius: f64,
        z_min: f64,
        z_max: f64,
    },
    /// Everything below height `z` (the table).
    Below { z: f64 },
}

#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    pub id: PartId,
    /// For people: the machine file's or cell file's name.
    pub name: String,
    pub solid: Solid,
    min: Vec3,
    max: Vec3,
}

const FAR: f64 = 1e9;

impl Obstacle {
    pub fn new(id: PartId, name: impl Into<String>, solid: Solid) -> Self {
        let (min, max) = match &solid {
            Solid::Box { min, max } => (*min, *max),
            Solid::Cylinder {
                centre,
                radius,
                z_min,
                z_max,
            } => (
                Vec3::new(centre[0] - radius, centre[1] - radius, *z_min),
                Vec3::new(centre[0] + radius, centre[1] + radius, *z_max),
            ),
            Solid::Below { z } => (Vec3::new(-FAR, -FAR, -FAR), Vec3::new(FAR, FAR, *z)),
        };
        Obstacle {
            id,
            name: name.into(),
            solid,
            min,
            max,
        }
    }

    /// Corners of this solid's axis-aligned bounding box.
    pub fn bounds(&self) -> (Vec3, Vec3) {
        (self.min, self.max)
    }

    /// Whether this solid's bounding box meets the box `lo..hi`.
    pub fn overlaps_aabb(&self, lo: Vec3, hi: Vec3) -> bool {
        !(lo.cmpgt(self.max).any() || hi.cmplt(self.min).any())
    }

    /// Whether the capsule `a–b` of radius `r` overlaps this solid.
    pub fn hits_capsule(&self, a: Vec3, b: Vec3, r: f64) -> bool {
        let lo = a.min(b) - Vec3::splat(r);
        let hi = a.max(b) + Vec3::splat(r);
        if lo.cmpgt(self.max).any() || hi.cmplt(self.min).any() {
            return false;
        }
        match &self.solid {
            Solid::Below { z } => a.z.min(b.z) - r < *z,
            Solid::Box { min, max } => {
                let half = (*max - *min) * 0.5;
                let centre = (*max + *min) * 0.5;
                exact(
                    a - centre,
                    b - centre,
                    r,
                    &Cuboid::new(half),
                    DPose3::IDENTITY,
                )
            }
            Solid::Cylinder {
                centre,
                radius,
                z_min,
                z_max,
            } => {
                // A segment within the cylinder's height meets it exactly when its
                // plan view comes within radius + r of the axis: no GJK needed.
                if a.z.min(b.z) >= *z_min && a.z.max(b.z) <= *z_max {
                    let axis = Vec3::new(centre[0], centre[1], 0.0);
                    let flat = |p: Vec3| Vec3::new(p.x, p.y, 0.0);
                    let d = crate::geom::point_segment_distance(axis, flat(a), flat(b));
                    return d < radius + r;
                }
                let c = Vec3::new(centre[0], centre[1], 0.5 * (z_min + z_max));
                // parry's cylinders stand on y; turn y onto z.
                let pose =
                    DPose3::from_rotation(DQuat::from_rotation_x(std::f64::consts::FRAC_PI_2));
                exact(
                    a - c,
                    b - c,
                    r,
                    &Cylinder::new(0.5 * (z_max - z_min), *radius),
                    pose,
                )
            }
        }
    }
}

fn exact(a: Vec3, b: Vec3, r: f64, shape: &dyn parry3d_f64::shape::Shape, pose: DPose3) -> bool {
    let capsule = Capsule::new(a, b, r);
    intersection_test(&DPose3::IDENTITY, &capsule, &pose, shape)
        .map(|i| i.intersecting)
        .unwrap_or(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn box_cylinder_and_table() {
        let b = Obstacle::new(
            PartId::Body(0),
            "box",
            Solid::Box {
                min: Vec3::ZERO,
                max: Vec3::ONE,
            },
        );
        assert!(b.hits_capsule(Vec3::new(-1.0, 0.5, 0.5), Vec3::new(2.0, 0.5, 0.5), 0.01));
        assert!(!b.hits_capsule(Vec3::new(-1.0, 0.5, 1.2), Vec3::new(2.0, 0.5, 1.2), 0.1));
        assert!(b.hits_capsule(Vec3::new(-1.0, 0.5, 1.2), Vec3::new(2.0, 0.5, 1.2), 0.25));
        let c = Obstacle::new(
            PartId::Obstacle(0),
            "cyl",
            Solid::Cylinder {
                centre: [0.0, 0.0],
                radius: 1.0,
                z_min: 0.0,
                z_max: 2.0,
            },
        );
        // Just outside the round side, then just inside.
        assert!(!c.hits_capsule(Vec3::new(1.2, -1.0, 1.0), Vec3::new(1.2, 1.0, 1.0), 0.1));
        assert!(c.hits_capsule(Vec3::new(1.05, -1.0, 1.0), Vec3::new(1.05, 1.0, 1.0), 0.1));
        // Within the height: the plan-view fast path, either side of the surface.
        assert!(c.hits_capsule(Vec3::new(1.09, -1.0, 0.5), Vec3::new(1.09, 1.0, 1.5), 0.1));
        assert!(!c.hits_capsule(Vec3::new(1.11, -1.0, 0.5), Vec3::new(1.11, 1.0, 1.5), 0.1));
        // Above the top face but within reach of the radius.
        assert!(c.hits_capsule(Vec3::new(-0.5, 0.0, 2.05), Vec3::new(0.5, 0.0, 2.05), 0.1));
        assert!(!c.hits_capsule(Vec3::new(-0.5, 0.0, 2.2), Vec3::new(0.5, 0.0, 2.2), 0.1));
        let t = Obstacle::new(PartId::Table, "table", Solid::Below { z: 0.0 });
        assert!(t.hits_capsule(Vec3::new(0.0, 0.0, 0.05), Vec3::new(1.0, 0.0, 0.5), 0.06));
        assert!(!t.hits_capsule(Vec3::new(0.0, 0.0, 0.05), Vec3::new(1.0, 0.0, 0.5), 0.04));
    }
}
