use super::{Vec3, point_segment_distance};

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
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut max_deviation = 0.0f64;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((first, last)) = stack.pop() {
        if last <= first + 1 {
            continue;
        }
        let (a, b) = (points[first], points[last]);
        let mut worst = 0.0;
        let mut worst_at = first;
        for (k, &p) in points[first + 1..last].iter().enumerate() {
            let d = point_segment_distance(p, a, b);
            if d > worst {
                worst = d;
                worst_at = first + 1 + k;
            }
        }
        if worst > epsilon {
            keep[worst_at] = true;
            stack.push((worst_at, last));
            stack.push((first, worst_at));
        } else {
            max_deviation = max_deviation.max(worst);
        }
    }
    Simplified {
        indices: (0..n).filter(|&i| keep[i]).collect(),
        max_deviation,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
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
