//! The curve as the fit measures it: a thinned, evenly dense copy with each point's
//! allowance at the input's sharp corners.

use crate::geom::{Vec3, simplify};

/// A corner of the input that no bend radius can make: the curve turns there faster
/// than the wire can follow, so the wire's arc cuts it.
#[derive(Clone, Debug, PartialEq)]
pub struct SharpCorner {
    /// Index of the input point at the corner (the middle one of a tight cluster).
    pub index: usize,
    /// The curve's turning there (rad).
    pub angle: f64,
    /// The arc-length range of the input (m) where the wire's arc may stand off it.
    pub zone: (f64, f64),
    /// R'·(sec(θ/2) − 1): how far the released arc lies inside the sharp corner (m).
    pub rounding: f64,
}

/// The points the fit measures, their arc length along the input, and the extra
/// distance allowed at each (non-zero only near sharp corners).
pub struct WorkCurve {
    pub points: Vec<Vec3>,
    pub arc_length: Vec<f64>,
    pub slack: Vec<f64>,
    /// Index into the input of the input point each work point lies on or after.
    pub source: Vec<usize>,
    pub corners: Vec<SharpCorner>,
    /// Where the input turns more than a corner may, faster than the wire can.
    pub tight_turns: Vec<TightTurn>,
}

/// Neighbouring vertices of the thinned input that turn, together, more than 135°
/// over less than their arcs' setbacks: curvature the wire cannot follow.
#[derive(Clone, Debug, PartialEq)]
pub struct TightTurn {
    /// Input indices of the first and last vertex.
    pub first: usize,
    pub last: usize,
    /// Their summed turning (rad) and the radius it amounts to (m).
    pub angle: f64,
    pub radius: f64,
    /// Arc-length range of the input it affects (m).
    pub zone: (f64, f64),
}

/// Turning (rad) of the polyline at interior vertex `k` of `p`.
fn turning(p: &[Vec3], k: usize) -> f64 {
    let (a, b) = ((p[k] - p[k - 1]).normalize(), (p[k + 1] - p[k]).normalize());
    a.cross(b).length().atan2(a.dot(b))
}

/// Arc length of each input point (m).
pub fn cumulative_length(points: &[Vec3]) -> Vec<f64> {
    let mut s = vec![0.0; points.len()];
    for j in 1..points.len() {
        s[j] = s[j - 1] + points[j].distance(points[j - 1]);
    }
    s
}

/// Curves wider than the tolerance's fiftieth are thinned by RDP first (the thinned
/// polyline stays within it of the input), then every segment is split to at most
/// `spacing` so the fit's point distances see the whole input.
pub fn work_curve(
    input: &[Vec3],
    tolerance: f64,
    spacing: f64,
    released_radius: &dyn Fn(f64) -> Option<f64>,
) -> WorkCurve {
    let thin = simplify(input, 0.02 * tolerance).indices;
    let length = cumulative_length(input);
    let (corners, tight_turns) = sharp_corners(input, &thin, &length, tolerance, released_radius);
    let mut points = Vec::new();
    let mut arc_length = Vec::new();
    let mut source = Vec::new();
    for w in thin.windows(2) {
        let (a, b) = (input[w[0]], input[w[1]]);
        let pieces = ((a.distance(b) / spacing).ceil() as usize).max(1);
        for k in 0..pieces {
            let f = k as f64 / pieces as f64;
            points.push(a + (b - a) * f);
            arc_length.push(length[w[0]] + (length[w[1]] - length[w[0]]) * f);
            source.push(w[0]);
        }
    }
    let last = input.len() - 1;
    points.push(input[last]);
    arc_length.push(length[last]);
    source.push(last);
    let slack = arc_length.iter().map(|&s| slack_at(&corners, s)).collect();
    WorkCurve {
        points,
        arc_length,
        slack,
        source,
        corners,
        tight_turns,
    }
}

/// The allowance beyond the tolerance at arc length `s` of the input (m).
pub fn slack_at(corners: &[SharpCorner], s: f64) -> f64 {
    corners
        .iter()
        .filter(|c| (c.zone.0..=c.zone.1).contains(&s))
        .map(|c| c.rounding)
        .fold(0.0, f64::max)
}

/// Corners of the thinned input the wire must cut by more than a tenth of the
/// tolerance. Neighbouring vertices whose straight cannot hold both their arcs'
/// setbacks turn faster than the wire can and count as one corner, with their summed
/// turning, up to 135°; tighter turns are not corners but curvature the machine cannot
/// follow (reported by the fit).
fn sharp_corners(
    input: &[Vec3],
    thin: &[usize],
    length: &[f64],
    tolerance: f64,
    released_radius: &dyn Fn(f64) -> Option<f64>,
) -> (Vec<SharpCorner>, Vec<TightTurn>) {
    let p: Vec<Vec3> = thin.iter().map(|&i| input[i]).collect();
    let mut tight = Vec::new();
    if p.len() < 3 {
        return (Vec::new(), tight);
    }
    let setback = |k: usize| {
        let a = turning(&p, k);
        released_radius(a).map_or(f64::INFINITY, |r| r * (a / 2.0).tan())
    };
    let mut out = Vec::new();
    let mut k = 1;
    while k + 1 < p.len() {
        let mut last = k;
        while last + 2 < p.len()
            && p[last].distance(p[last + 1]) < setback(last) + setback(last + 1)
        {
            last += 1;
        }
        let incoming = (p[k] - p[k - 1]).normalize();
        let outgoing = (p[last + 1] - p[last]).normalize();
        let angle = incoming
            .cross(outgoing)
            .length()
            .atan2(incoming.dot(outgoing));
        let summed: f64 = (k..=last).map(|j| turning(&p, j)).sum();
        if summed > 135f64.to_radians() {
            let span = p[k].distance(p[last]);
            // Three or more vertices: the circle through the first, middle and last;
            // two: half the straight between them (a U-turn).
            let radius = if last >= k + 2 {
                let (a, b, c) = (p[k], p[(k + last) / 2], p[last]);
                let area2 = (b - a).cross(c - a).length();
                if area2 > 1e-18 {
                    a.distance(b) * b.distance(c) * c.distance(a) / (2.0 * area2)
                } else {
                    span / 2.0
                }
            } else {
                span / 2.0
            };
            let reach = released_radius(std::f64::consts::FRAC_PI_2).unwrap_or(0.0);
            tight.push(TightTurn {
                first: thin[k],
                last: thin[last],
                angle: summed,
                radius,
                zone: (length[thin[k]] - reach, length[thin[last]] + reach),
            });
        } else if let Some(r) = released_radius(angle) {
            let rounding = r * (1.0 / (angle / 2.0).cos() - 1.0);
            if rounding > 0.1 * tolerance {
                let reach = r * (angle / 2.0).tan();
                out.push(SharpCorner {
                    index: thin[(k + last) / 2],
                    angle,
                    zone: (length[thin[k]] - reach, length[thin[last]] + reach),
                    rounding,
                });
            }
        }
        k = last + 1;
    }
    (out, tight)
}

/// The curve's turning from its start up to each point (rad): the sum of the angles
/// between consecutive chords.
pub fn cumulative_turning(points: &[Vec3]) -> Vec<f64> {
    let mut out = vec![0.0; points.len()];
    for j in 1..points.len() {
        let turn = if j + 1 < points.len() {
            let (u, v) = (points[j] - points[j - 1], points[j + 1] - points[j]);
            let (u, v) = (u.normalize(), v.normalize());
            u.cross(v).length().atan2(u.dot(v))
        } else {
            0.0
        };
        out[j] = out[j - 1] + turn;
    }
    out
}

/// Indices of the points where the cumulative turning passes Δ/2, 3Δ/2, …, plus both
/// ends: on an arc, vertices every ρ·Δ; one vertex at a sharp corner.
pub fn at_equal_turning(turning: &[f64], delta: f64) -> Vec<usize> {
    let n = turning.len();
    let mut out = vec![0];
    let mut next = 0.5 * delta;
    for (j, &t) in turning.iter().enumerate().take(n - 1).skip(1) {
        if t >= next {
            out.push(j);
            next += delta * ((t - next) / delta).floor() + delta;
        }
    }
    out.push(n - 1);
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Vec<Vec3> {
        let corners = [
            (0.0, 0.0),
            (40.0, 0.0),
            (40.0, 40.0),
            (0.0, 40.0),
            (0.0, 10.0),
        ];
        let mut out = Vec::new();
        for w in corners.windows(2) {
            for k in 0..100 {
                let f = k as f64 / 100.0;
                out.push(Vec3::new(
                    (w[0].0 + (w[1].0 - w[0].0) * f) * 1e-3,
                    (w[0].1 + (w[1].1 - w[0].1) * f) * 1e-3,
                    0.0,
                ));
            }
        }
        out.push(Vec3::new(0.0, 10e-3, 0.0));
        out
    }

    #[test]
    fn a_squares_corners_are_sharp_and_its_sides_are_not() {
        let r = |_: f64| Some(11e-3);
        let w = work_curve(&square(), 1e-3, 1e-3, &r);
        assert_eq!(w.corners.len(), 3);
        for c in &w.corners {
            assert!((c.angle - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
            assert!((c.rounding - 11e-3 * (2f64.sqrt() - 1.0)).abs() < 1e-12);
            assert!((c.zone.1 - c.zone.0 - 22e-3).abs() < 1e-9);
        }
        // Mid-side points get no allowance; the corner points get the rounding.
        assert_eq!(slack_at(&w.corners, 20e-3), 0.0);
        assert!((slack_at(&w.corners, 40e-3) - w.corners[0].rounding).abs() < 1e-15);
        // Evenly dense: no gap above the spacing.
        assert!(
            w.points
                .windows(2)
                .all(|p| p[0].distance(p[1]) <= 1e-3 + 1e-12)
        );
    }

    #[test]
    fn a_smooth_arc_has_no_sharp_corner() {
        let arc: Vec<Vec3> = (0..=2000)
            .map(|k| {
                let t = k as f64 / 2000.0 * 3.0;
                Vec3::new(30e-3 * t.cos(), 30e-3 * t.sin(), 0.0)
            })
            .collect();
        let r = |_: f64| Some(11e-3);
        assert!(work_curve(&arc, 1e-3, 1e-3, &r).corners.is_empty());
    }
}
