use super::Vec3;
use parry3d_f64::query::PointQuery;
use parry3d_f64::shape::Polyline;
use serde::Serialize;

/// Chord error of a wire shape sampled to measure its deviation from a curve (m): every
/// command that reports a deviation (bendset, simulate, plan, check) samples with this,
/// so they agree to the last printed digit.
pub const MEASURE_CHORD: f64 = 1e-6;

/// How far one curve's points lie from another curve (m).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct Deviation {
    pub max: f64,
    pub mean: f64,
    /// Index of the point with the largest distance.
    pub worst_index: usize,
}

/// Distance queries against a polyline, accelerated by parry's bounding-volume tree
/// so a million-point curve against a thousand-segment shape stays fast.
pub struct PolylineDistance {
    line: Option<Polyline>,
    single: Vec3,
}

impl PolylineDistance {
    pub fn new(points: &[Vec3]) -> Self {
        assert!(!points.is_empty(), "a polyline needs at least one point");
        let line = (points.len() >= 2).then(|| Polyline::new(points.to_vec(), None));
        PolylineDistance {
            line,
            single: points[0],
        }
    }

    pub fn distance(&self, p: Vec3) -> f64 {
        match &self.line {
            Some(l) => l.distance_to_local_point(p, true),
            None => p.distance(self.single),
        }
    }
}

/// Distance of every point of `desired` to the polyline `shape`: max and mean.
pub fn deviation(desired: &[Vec3], shape: &[Vec3]) -> Deviation {
    if desired.is_empty() || shape.is_empty() {
        return Deviation::default();
    }
    let q = PolylineDistance::new(shape);
    let mut dev = Deviation::default();
    let mut sum = 0.0;
    for (i, &p) in desired.iter().enumerate() {
        let d = q.distance(p);
        sum += d;
        if d > dev.max {
            dev.max = d;
            dev.worst_index = i;
        }
    }
    dev.mean = sum / desired.len() as f64;
    dev
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::point_segment_distance;

    #[test]
    fn agrees_with_brute_force() {
        let shape: Vec<Vec3> = (0..50)
            .map(|i| {
                let t = i as f64 * 0.2;
                Vec3::new(t.cos(), t.sin(), 0.1 * t)
            })
            .collect();
        let desired: Vec<Vec3> = (0..300)
            .map(|i| {
                let t = i as f64 * 0.033;
                Vec3::new(1.1 * t.cos(), t.sin(), 0.1 * t + 0.05 * (7.0 * t).sin())
            })
            .collect();
        let dev = deviation(&desired, &shape);
        let brute: Vec<f64> = desired
            .iter()
            .map(|&p| {
                shape
                    .windows(2)
                    .map(|w| point_segment_distance(p, w[0], w[1]))
                    .fold(f64::INFINITY, f64::min)
            })
            .collect();
        let max = brute.iter().cloned().fold(0.0, f64::max);
        let mean = brute.iter().sum::<f64>() / brute.len() as f64;
        assert!((dev.max - max).abs() < 1e-12);
        assert!((dev.mean - mean).abs() < 1e-12);
        assert!(dev.max > 0.05);
    }
}
