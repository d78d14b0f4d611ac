//! Geometry that knows nothing of wires or machines: rigid frames, polylines,
//! screw-motion pieces (straights and helices), 3D Ramer–Douglas–Peucker and
//! curve-to-curve deviation.

mod chain;
mod deviation;
mod frame;
pub mod linalg;
mod polyline;
mod rdp;
mod rounded;
mod segment;

pub use chain::{Chain, Piece, Screw};
pub use deviation::{Deviation, MEASURE_CHORD, PolylineDistance, deviation};
pub use frame::Frame;
pub use polyline::{point_segment_distance, polyline_length};
pub use rdp::{Simplified, simplify};
pub use rounded::RoundedCorner;
pub use segment::segment_segment_distance2;

pub use glamx::{DMat3 as Mat3, DVec3 as Vec3};

/// Rotation matrix about a unit `axis` by `angle` (right-handed).
pub fn rotation(axis: Vec3, angle: f64) -> Mat3 {
    Mat3::from_axis_angle(axis, angle)
}
