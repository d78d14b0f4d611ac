use super::Vec3;
use rayon::prelude::*;

/// Ranges longer than this are scanned in parallel.
const PARALLEL_SCAN: usize = 1 << 15;

/// Squared distances to one segment, with its constants hoisted out of the scan.
struct SegmentScan {
    a: Vec3,
    ab: Vec3,
    inv_len2: f64,
}

impl SegmentScan {
    fn new(a: Vec3, b: Vec3) -> Self {
        let ab = b - a;
        let len2 = ab.length_squared();
        SegmentScan {
            a,
            ab,
            inv_len2: if len2 > 0.0 { 1.0 / len2 } else { 0.0 },
        }
    }

    #[inline]
    fn distance2(&self, p: Vec3) -> f64 {
        let ap = p - self.a;
        let t = (ap.dot(self.ab) * self.inv_len2).clamp(0.0, 1.0);
        (ap - self.ab * t).length_squared()
    }

    /// Largest squared distance in `points` and its index (first of equals).
    fn farthest(&self, points: &[Vec3]) -> (f64, usize) {
        let scan = |(best, at): (f64, usize), (i, &p): (usize, &Vec3)| {
            let d = self.distance2(p);
            if d > best { (d, i) } else { (best, at) }
        };
        if points.len() < PARALLEL_SCAN {
            return points.iter().enumerate().fold((0.0, 0), scan);
        }
        points
            .par_iter()
            .enumerate()
            .fold(|| (0.0, usize::MAX), scan)
            .reduce(
                || (0.0, usize::MAX),
                |x, y| {
                    if y.0 > x.0 || (y.0 == x.0 && y.1 < x.1) {
                        y
                    } else {
                        x
                    }
                },
            )
    }
}

/// Result of a Ramer–Douglas–Peucker simplification.
#[derive(Clone, Debug, PartialEq)]
pub struct Simplified {
    /// Indices into the input of the kept vertices, increasing; first and last always kept.
    pub indices: Vec<usize>,
    /// The largest distance of any input point from the simplified segment that
    /// covers it (m). Never exceeds the tolerance.
    pub max_deviation: f64,
}

/// 3D Ramer–Douglas–Peucker with tolerance `epsilon` (m).
///
/// Iterative with an explicit stack, so a million-point curve cannot overflow the
/// call stack. Distances are to the covering *segment*, not its infinite line, so
/// curves that fold back on themselves (a closed loop whose ends meet) are kept.
pub fn simplify(points: &[Vec3], epsilon: f64) -> Simplified {
    let n = points.len();
    if n <= 2 {
        return Simplified {
            indices: (0..n).collect(),
            max_deviation: 0.0,
        };
    }
    let (inner, max_deviation) = simplify_range(points, 0, n - 1, epsilon, 0);
    let mut indices = Vec::with_capacity(inner.len() + 2);
    indices.push(0);
    indices.extend(inner);
    indices.push(n - 1);
    Simplified {
        indices,
        max_deviation,
    }
}

/// Ranges this long split their two halves across threads, to this depth; deeper or
/// shorter ones run on the explicit stack (so no input can nest calls deeply).
const PARALLEL_RANGE: usize = 1 << 14;
const PARALLEL_DEPTH: u32 = 24;

/// Kept vertices strictly inside `first..last`, in order, and the range's deviation.
fn simplify_range(
    points: &[Vec3],
    first: usize,
    last: usize,
    epsilon: f64,
    depth: u32,
) -> (Vec<usize>, f64) {
    if last - first < PARALLEL_RANGE || depth >= PARALLEL_DEPTH {
        return simplify_serial(points, first, last, epsilon);
    }
    let scan = SegmentScan::new(points[first], points[last]);
    let (worst2, k) = scan.farthest(&points[first + 1..last]);
    let worst = worst2.sqrt();
    if worst <= epsilon {
        return (Vec::new(), worst);
    }
    let split = first + 1 + k.min(last - first - 2);
    let ((mut left, dl), (right, dr)) = rayon::join(
        || simplify_range(points, first, split, epsilon, depth + 1),
        || simplify_range(points, split, last, epsilon, depth + 1),
    );
    left.push(split);
    left.extend(right);
    (left, dl.max(dr))
}

fn simplify_serial(points: &[Vec3], first: usize, last: usize, epsilon: f64) -> (Vec<usize>, f64) {
    let mut kept = Vec::new();
    let mut max_deviation = 0.0f64;
    let mut stack = vec![(first, last)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let scan = SegmentScan::new(points[a], points[b]);
        let (worst2, k) = scan.farthest(&points[a + 1..b]);
        let worst = worst2.sqrt();
        if worst > epsilon {
            let at = a + 1 + k.min(b - a - 2);
            kept.push(at);
            stack.push((at, b));
            stack.push((a, at));
        } else {
            max_deviation = max_deviation.max(worst);
        }
    }
    kept.sort_unstable();
    (kept, max_deviation)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geom::point_segment_distance;
    use proptest::prelude::*;

    #[test]
    fn straight_line_keeps_ends() {
        let pts: Vec<Vec3> = (0..100).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect();
        let s = simplify(&pts, 1e-3);
        assert_eq!(s.indices, vec![0, 99]);
        assert!(s.max_deviation < 1e-12);
    }

    #[test]
    fn corner_is_kept() {
        let mut pts: Vec<Vec3> = (0..=10).map(|i| Vec3::new(i as f64, 0.0, 0.0)).collect();
        pts.extend((1..=10).map(|i| Vec3::new(10.0, i as f64, 0.0)));
        let s = simplify(&pts, 0.01);
        assert_eq!(s.indices, vec![0, 10, 20]);
    }

    #[test]
    fn closed_loop_is_not_collapsed() {
        // A square whose last point equals its first: the chord is degenerate.
        let pts = [
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::Y,
            Vec3::ZERO,
        ];
        let s = simplify(&pts, 0.1);
        assert_eq!(s.indices, vec![0, 1, 2, 3, 4]);
    }

    #[test]
    fn a_deep_split_chain_does_not_overflow() {
        // Every split lands next to the range's start, so a recursive RDP would nest
        // 20,000 calls deep (and this input is RDP's quadratic worst case).
        let pts: Vec<Vec3> = (0..20_000)
            .map(|i| Vec3::new(i as f64, (i % 2) as f64, 0.0))
            .collect();
        let s = simplify(&pts, 0.1);
        assert_eq!(s.indices.len(), pts.len());
    }

    #[test]
    fn parallel_halves_agree_with_the_serial_stack() {
        let pts: Vec<Vec3> = (0..300_000u64)
            .map(|i| {
                let t = i as f64 * 2e-4;
                let wobble = ((i * 7919) % 1000) as f64 * 1e-6;
                Vec3::new(t.cos(), t.sin() + wobble, 0.05 * t)
            })
            .collect();
        let s = simplify(&pts, 2e-3);
        let (inner, dev) = simplify_serial(&pts, 0, pts.len() - 1, 2e-3);
        assert!(s.indices.len() > 50);
        assert_eq!(s.indices[1..s.indices.len() - 1], inner[..]);
        assert_eq!(s.max_deviation, dev);
    }

    #[test]
    fn parallel_scan_agrees_with_serial() {
        let pts: Vec<Vec3> = (0..200_000)
            .map(|i| {
                let t = i as f64 * 1e-4;
                Vec3::new(t.cos(), t.sin(), 0.01 * (37.0 * t).sin())
            })
            .collect();
        let scan = SegmentScan::new(pts[0], pts[pts.len() - 1]);
        let serial = pts.iter().enumerate().fold((0.0, 0), |(b, a), (i, p)| {
            let d = scan.distance2(*p);
            if d > b { (d, i) } else { (b, a) }
        });
        assert_eq!(scan.farthest(&pts), serial);
    }

    proptest! {
        #[test]
        fn every_point_is_within_tolerance(
            ys in proptest::collection::vec(-1.0f64..1.0, 3..200),
            eps in 0.01f64..0.5,
        ) {
            let pts: Vec<Vec3> = ys.iter().enumerate()
                .map(|(i, &y)| Vec3::new(i as f64 * 0.1, y, y * y)).collect();
            let s = simplify(&pts, eps);
            prop_assert!(s.max_deviation <= eps);
            // Independent check against the kept polyline.
            for w in s.indices.windows(2) {
                for p in &pts[w[0]..=w[1]] {
                    let d = point_segment_distance(*p, pts[w[0]], pts[w[1]]);
                    prop_assert!(d <= s.max_deviation + 1e-12);
                }
            }
        }
    }
}
