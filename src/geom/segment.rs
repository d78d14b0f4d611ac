use super::Vec3;

/// Squared distance between segments `p0–p1` and `q0–q1` (closest points by clamped
/// parameters; exact for parallel and degenerate segments).
pub fn segment_segment_distance2(p0: Vec3, p1: Vec3, q0: Vec3, q1: Vec3) -> f64 {
    let d1 = p1 - p0;
    let d2 = q1 - q0;
    let r = p0 - q0;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let (s, t);
    if a <= f64::EPSILON && e <= f64::EPSILON {
        return r.length_squared();
    }
    if a <= f64::EPSILON {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= f64::EPSILON {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let mut s0 = if denom > 1e-18 * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let mut t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t0 = 0.0;
                s0 = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t0 = 1.0;
                s0 = ((b - c) / a).clamp(0.0, 1.0);
            }
            s = s0;
            t = t0;
        }
    }
    (p0 + d1 * s - (q0 + d2 * t)).length_squared()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(p0: Vec3, p1: Vec3, q0: Vec3, q1: Vec3) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            let p = p0.lerp(p1, i as f64 / n as f64);
            // Exact inner minimisation over the second segment.
            best = best.min(crate::geom::point_segment_distance(p, q0, q1).powi(2));
        }
        best
    }

    #[test]
    fn known_cases() {
        let d = segment_segment_distance2(
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(0.5, 1.0, -1.0),
            Vec3::new(0.5, 1.0, 1.0),
        );
        assert!((d - 1.0).abs() < 1e-15);
        let d = segment_segment_distance2(
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(2.0, 0.0, 0.0),
            Vec3::new(3.0, 0.0, 0.0),
        );
        assert!((d - 1.0).abs() < 1e-15);
        let d = segment_segment_distance2(
            Vec3::ZERO,
            Vec3::X,
            Vec3::new(0.2, 0.5, 0.0),
            Vec3::new(0.8, 0.5, 0.0),
        );
        assert!((d - 0.25).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn never_above_sampled_minimum(c in proptest::collection::vec(-1.0f64..1.0, 12)) {
            let v = |i: usize| Vec3::new(c[i], c[i + 1], c[i + 2]);
            let exact = segment_segment_distance2(v(0), v(3), v(6), v(9));
            let sampled = brute(v(0), v(3), v(6), v(9));
            prop_assert!(exact <= sampled + 1e-12);
            prop_assert!(sampled - exact < 2e-4, "{} vs {}", exact, sampled);
        }
    }
}
