use super::{BENDSET_FORMAT, Bend, BendSet};
use crate::geom::{Frame, Mat3, Vec3};
use crate::{Error, Result};
use std::f64::consts::PI;

/// Vertices turning less than this (rad) are straight pass-through points, not bends.
const STRAIGHT_ANGLE: f64 = 1e-7;

/// What the bend-set builder needs from the wire and the machine (m).
#[derive(Clone, Copy, Debug)]
pub struct BendParams {
    pub wire_diameter: f64,
    /// Centre-line bend radius R = r_centre + d/2.
    pub bend_radius: f64,
    pub grip_allowance: f64,
    /// The shortest free flange the machine's punch can still press.
    pub min_flange: f64,
    /// Merge two bends whose straight cannot hold both setbacks, instead of failing.
    pub merge_short: bool,
}

/// Two bends merged into one because the straight between them was too short.
#[derive(Clone, Debug, PartialEq)]
pub struct Merge {
    /// 0-based indices of the two bends, numbered as they were before this merge.
    pub first: usize,
    pub second: usize,
    /// Straight length available and needed (m).
    pub available: f64,
    pub needed: f64,
    /// The merged vertex (input coordinates, m) and how far it moved from either
    /// original vertex at most (m).
    pub vertex: Vec3,
    pub moved: f64,
}

/// A bend set and how it was obtained from the polyline.
#[derive(Clone, Debug)]
pub struct Built {
    pub bend_set: BendSet,
    /// The polyline whose vertices became the bends (after merges and dropping
    /// straight pass-through vertices).
    pub vertices: Vec<Vec3>,
    /// For each vertex, the index in the input polyline it came from (merged vertices
    /// take the first of the pair).
    pub source_index: Vec<usize>,
    pub merges: Vec<Merge>,
    /// Interior vertices dropped because the polyline runs straight through them.
    pub straight_vertices: usize,
}

struct Geometry {
    dirs: Vec<Vec3>,
    lengths: Vec<f64>,
    /// Turning angle at each interior vertex (index j ↔ vertex j, 1..m-1).
    angles: Vec<f64>,
}

fn geometry(pts: &[Vec3]) -> Geometry {
    let dirs: Vec<Vec3> = pts.windows(2).map(|w| (w[1] - w[0]).normalize()).collect();
    let lengths = pts.windows(2).map(|w| w[0].distance(w[1])).collect();
    let mut angles = vec![0.0; pts.len()];
    for j in 1..pts.len() - 1 {
        angles[j] = turning_angle(dirs[j - 1], dirs[j]);
    }
    Geometry {
        dirs,
        lengths,
        angles,
    }
}

/// Angle between unit directions, accurate near 0 and π (atan2 of cross and dot).
fn turning_angle(a: Vec3, b: Vec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// Signed angle from `a` to `b` about unit `axis` (both perpendicular to it).
fn signed_angle(a: Vec3, b: Vec3, axis: Vec3) -> f64 {
    a.cross(b).dot(axis).atan2(a.dot(b))
}

/// Midpoint of the closest approach of two lines, or `None` when they are nearly parallel.
fn closest_midpoint(p: Vec3, u: Vec3, q: Vec3, v: Vec3) -> Option<Vec3> {
    let w = p - q;
    let (b, d, e) = (u.dot(v), u.dot(w), v.dot(w));
    let denom = 1.0 - b * b;
    if denom < 1e-6 {
        return None;
    }
    let s = (b * e - d) / denom;
    let t = (e - b * d) / denom;
    Some(((p + u * s) + (q + v * t)) * 0.5)
}

fn label(index: usize, source_index: &[usize], lines: Option<&[usize]>) -> String {
    match lines.and_then(|l| l.get(source_index[index])) {
        Some(line) => format!(" (the vertex from input line {line})"),
        None => String::new(),
    }
}

/// Builds the bend set of a polyline whose first point is the held side.
///
/// `lines` optionally gives the input line of each polyline point, for messages.
pub fn build_bend_set(
    polyline: &[Vec3],
    params: &BendParams,
    lines: Option<&[usize]>,
) -> Result<Built> {
    let r = params.bend_radius;
    if !(r > 0.0 && params.wire_diameter > 0.0 && params.grip_allowance >= 0.0) {
        return Err(Error::Invalid(
            "bend radius and wire diameter must be positive, the grip allowance zero or more"
                .into(),
        ));
    }
    if polyline.len() < 2 {
        return Err(Error::Invalid(
            "a polyline needs at least two points".into(),
        ));
    }
    let mut pts: Vec<Vec3> = polyline.to_vec();
    let mut source_index: Vec<usize> = (0..pts.len()).collect();
    let mut merges = Vec::new();

    // Vertices the polyline runs straight through are not bends.
    let g = geometry(&pts);
    let keep: Vec<bool> = (0..pts.len())
        .map(|j| j == 0 || j == pts.len() - 1 || g.angles[j] >= STRAIGHT_ANGLE)
        .collect();
    let straight_vertices = keep.iter().filter(|k| !**k).count();
    let mut k = keep.iter();
    pts.retain(|_| *k.next().unwrap());
    let mut k = keep.iter();
    source_index.retain(|_| *k.next().unwrap());

    let g = loop {
        let g = geometry(&pts);
        let m = pts.len() - 1; // number of edges; bends are vertices 1..m-1
        let setback = |j: usize| {
            if j == 0 || j == m {
                0.0
            } else {
                r * (g.angles[j] / 2.0).tan()
            }
        };
        for j in 1..m {
            if g.angles[j] > PI - 1e-6 {
                return Err(Error::Bend {
                    index: j - 1,
                    message: format!(
                        "turns back on itself ({:.3}°){}; a bend must be under 180°",
                        g.angles[j].to_degrees(),
                        label(j, &source_index, lines)
                    ),
                });
            }
        }
        // First edge holds bend 1's setback; the last edge its bend's setback (the
        // free flange is topped up separately); edges between bends hold both.
        let mut short = None;
        for e in 0..m {
            let needed = setback(e) + setback(e + 1);
            if g.lengths[e] < needed - 1e-12 {
                short = Some((e, needed));
                break;
            }
        }
        let Some((e, needed)) = short else { break g };
        let available = g.lengths[e];
        let missing = needed - available;
        let interior = e >= 1 && e + 1 < m;
        if !(params.merge_short && interior) {
            let hint = if interior {
                "; loosen the tolerance, use a thinner wire or a smaller centre roller, or let such bends be merged"
            } else {
                "; loosen the tolerance or move the curve's end point"
            };
            let (index, what) = if e == 0 {
                (
                    0,
                    "the straight from the curve's start to this bend".to_string(),
                )
            } else if e + 1 == m {
                (
                    m - 2,
                    "the straight from this bend to the curve's end".to_string(),
                )
            } else {
                (
                    e - 1,
                    format!("the straight between this bend and bend {}", e + 1),
                )
            };
            return Err(Error::Bend {
                index,
                message: format!(
                    "{what} is {:.3} mm long but the setbacks R·tan(θ/2) need {:.3} mm \
                     ({:.3} mm missing){}{hint}",
                    available * 1e3,
                    needed * 1e3,
                    missing * 1e3,
                    label(index + 1, &source_index, lines),
                ),
            });
        }
        // Merge vertices e and e+1 into the point where their outer edges come closest.
        let (a, b) = (pts[e], pts[e + 1]);
        let mid = (a + b) * 0.5;
        let vertex = closest_midpoint(a, g.dirs[e - 1], b, g.dirs[e + 1])
            .filter(|v| v.distance(mid) <= 2.0 * (available + needed))
            .unwrap_or(mid);
        merges.push(Merge {
            first: e - 1,
            second: e,
            available,
            needed,
            vertex,
            moved: vertex.distance(a).max(vertex.distance(b)),
        });
        pts[e] = vertex;
        pts.remove(e + 1);
        source_index.remove(e + 1);
    };

    let m = pts.len() - 1;
    let u0 = g.dirs[0];
    let axes: Vec<Vec3> = (1..m)
        .map(|j| g.dirs[j - 1].cross(g.dirs[j]).normalize())
        .collect();
    let z0 = axes
        .first()
        .copied()
        .unwrap_or_else(|| u0.any_orthonormal_vector());
    let start_frame = Frame::new(
        Mat3::from_cols(u0.cross(z0), u0, z0),
        pts[0] - u0 * params.grip_allowance,
    );

    let mut bends = Vec::with_capacity(m.saturating_sub(1));
    let mut s = params.grip_allowance; // arc length at the current vertex's edge start
    let mut prev_setback = 0.0;
    for j in 1..m {
        let theta = g.angles[j];
        let t = r * (theta / 2.0).tan();
        let start = s + g.lengths[j - 1] - prev_setback - t;
        let rotation = if j == 1 {
            0.0
        } else {
            signed_angle(axes[j - 2], axes[j - 1], g.dirs[j - 1])
        };
        bends.push(Bend {
            s: start,
            angle: theta,
            rotation,
            lift: 0.0,
        });
        s = start + theta * r;
        prev_setback = t;
    }
    let free = g.lengths[m - 1] - prev_setback;
    let trim_allowance = if bends.is_empty() {
        0.0
    } else {
        (params.min_flange - free).max(0.0)
    };
    let stock_length = s + free + trim_allowance;
    let bend_set = BendSet {
        format: BENDSET_FORMAT,
        wire_diameter: params.wire_diameter,
        bend_radius: r,
        grip_allowance: params.grip_allowance,
        trim_allowance,
        stock_length,
        start_frame,
        bends,
    };
    Ok(Built {
        bend_set,
        vertices: pts,
        source_index,
        merges,
        straight_vertices,
    })
}

/// A curve simplified by RDP and turned into a bend set.
#[derive(Clone, Debug)]
pub struct FromCurve {
    pub simplified: crate::geom::Simplified,
    pub built: Built,
}

/// Simplifies `curve` within `tolerance` (m) and builds its bend set.
pub fn bend_set_from_curve(
    curve: &crate::shape::Curve,
    tolerance: f64,
    params: &BendParams,
) -> Result<FromCurve> {
    if !(tolerance.is_finite() && tolerance > 0.0) {
        return Err(Error::Invalid(format!(
            "the simplification tolerance must be positive, got {} mm",
            tolerance * 1e3
        )));
    }
    let simplified = crate::geom::simplify(&curve.points, tolerance);
    let poly: Vec<Vec3> = simplified
        .indices
        .iter()
        .map(|&i| curve.points[i])
        .collect();
    let lines: Vec<usize> = simplified.indices.iter().map(|&i| curve.lines[i]).collect();
    let built = build_bend_set(&poly, params, Some(&lines))?;
    Ok(FromCurve { simplified, built })
}
