use super::Vec3;

pub fn polyline_length(points: &[Vec3]) -> f64 {
    points.windows(2).map(|w| w[0].distance(w[1])).sum()
}

/// Distance from `p` to the segment `a`–`b` (a degenerate segment is a point).
pub fn point_segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    if len2 == 0.0 {
        return p.distance(a);
    }
    let t = ((p - a).dot(ab) / len2).clamp(0.0, 1.0);
    p.distance(a + ab * t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_distance_cases() {
        let a = Vec3::ZERO;
        let b = Vec3::X;
        assert_eq!(point_segment_distance(Vec3::new(0.5, 2.0, 0.0), a, b), 2.0);
        assert_eq!(point_segment_distance(Vec3::new(-3.0, 4.0, 0.0), a, b), 5.0);
        assert_eq!(point_segment_distance(Vec3::new(1.0, 0.0, 0.0), a, a), 1.0);
        assert_eq!(polyline_length(&[a, b, Vec3::new(1.0, 2.0, 0.0)]), 3.0);
    }
}
