/// Shortest free flange the punch can press (m): along the internal common tangent of
/// the centre roller (radius `r_c`) and the die roller grown by the wire (`r_s + d`),
/// from the tangent point on the centre roller to the one on the die.
pub fn min_flange(r_c: f64, r_s: f64, c2c: f64, d: f64) -> f64 {
    let grown = r_s + d;
    let l_c = c2c * r_c / (r_c + grown);
    (l_c * l_c - r_c * r_c).sqrt() + ((c2c - l_c).powi(2) - grown * grown).sqrt()
}

/// Angle from +x at which a straight wire placed for bending touches the die (rad);
/// the punch's home angle is the same.
pub fn punch_home_angle(r_c: f64, r_s: f64, c2c: f64, d: f64) -> f64 {
    ((r_c + r_s + d) / c2c).acos()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::machine::defaults::*;

    #[test]
    fn min_flange_matches_reference() {
        let f =
            |d: f64| min_flange(CENTRE_ROLLER_RADIUS, SIDE_ROLLER_RADIUS, ROLLER_DISTANCE, d) * 1e3;
        assert!((f(1.6e-3) - 15.0).abs() < 0.05, "{}", f(1.6e-3));
        assert!((f(2.0e-3) - 14.5).abs() < 0.05, "{}", f(2.0e-3));
        assert!((f(2.6e-3) - 13.7).abs() < 0.05, "{}", f(2.6e-3));
    }

    #[test]
    fn internal_tangent_length_is_independent_of_split() {
        // The tangent length equals sqrt(c2c² − (r1 + r2)²) for any internal tangent.
        let (r_c, r_s, c, d): (f64, f64, f64, f64) = (0.01, 0.0065, 0.0235, 0.0016);
        let expected = (c * c - (r_c + r_s + d).powi(2)).sqrt();
        assert!((min_flange(r_c, r_s, c, d) - expected).abs() < 1e-15);
    }

    #[test]
    fn home_angle_is_where_the_wire_touches_the_die() {
        let (r_c, r_s, c, d): (f64, f64, f64, f64) = (0.01, 0.0065, 0.0235, 0.0016);
        let a = punch_home_angle(r_c, r_s, c, d);
        // Wire centre line turned by `a` about the centre axis: tangent point and direction.
        let r = r_c + d / 2.0;
        let (px, py) = (r * a.cos(), r * a.sin());
        let (tx, ty) = (-a.sin(), a.cos());
        // Distance of the die centre (c, 0) from that line, by the 2D cross product.
        let dist = ((c - px) * ty - (0.0 - py) * tx).abs();
        assert!((dist - (r_s + d / 2.0)).abs() < 1e-15);
        // And the contact lies on the held side (negative along the tangent), one
        // minimum flange away from the centre roller's tangent point.
        let along = (c - px) * tx + (0.0 - py) * ty;
        assert!((along + min_flange(r_c, r_s, c, d)).abs() < 1e-12);
    }
}
