//! First contact of a roller moving on a circle about the centre axis with the wire's
//! centre line grown by the contact distance — solved in closed form, not by sweeping.

use parry3d_f64::glamx::DVec2 as Vec2;
use std::f64::consts::TAU;

/// Travel `u ∈ [0, max_travel]` at which the point `c·(cos(a0 + dir·u), sin(a0 + dir·u))`
/// first comes within `rho` of any segment; `Some(0.0)` if it starts there.
pub fn first_contact(
    c: f64,
    a0: f64,
    dir: f64,
    max_travel: f64,
    segments: &[[Vec2; 2]],
    rho: f64,
) -> Option<f64> {
    let at = |u: f64| Vec2::from_angle(a0 + dir * u) * c;
    let start = at(0.0);
    if segments
        .iter()
        .any(|s| point_segment(start, s[0], s[1]) <= rho)
    {
        return Some(0.0);
    }
    let travel = |alpha: f64| (dir * (alpha - a0)).rem_euclid(TAU);
    let mut best = f64::INFINITY;
    let mut consider = |alpha: f64| {
        let u = travel(alpha);
        if u <= max_travel && u < best {
            best = u;
        }
    };
    for s in segments {
        let (a, b) = (s[0], s[1]);
        let ab = b - a;
        let len = ab.length();
        if len > 0.0 {
            let e = ab / len;
            let n = e.perp();
            let gamma = n.y.atan2(n.x);
            for k in [n.dot(a) + rho, n.dot(a) - rho] {
                if k.abs() <= c {
                    let delta = (k / c).acos();
                    for alpha in [gamma + delta, gamma - delta] {
                        let t = e.dot(Vec2::from_angle(alpha) * c - a);
                        if (0.0..=len).contains(&t) {
                            consider(alpha);
                        }
                    }
                }
            }
        }
        for q in [a, b] {
            let m = q.length();
            if m > 0.0 {
                let cos_v = (c * c + m * m - rho * rho) / (2.0 * c * m);
                if cos_v.abs() <= 1.0 {
                    let v = cos_v.acos();
                    let phi = q.y.atan2(q.x);
                    consider(phi + v);
                    consider(phi - v);
                }
            }
        }
    }
    best.is_finite().then_some(best)
}

pub fn point_segment(p: Vec2, a: Vec2, b: Vec2) -> f64 {
    let ab = b - a;
    let l2 = ab.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + ab * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn brute(c: f64, a0: f64, dir: f64, max: f64, segs: &[[Vec2; 2]], rho: f64) -> Option<f64> {
        let steps = 200_000;
        (0..=steps)
            .map(|i| max * i as f64 / steps as f64)
            .find(|&u| {
                let p = Vec2::from_angle(a0 + dir * u) * c;
                segs.iter().any(|s| point_segment(p, s[0], s[1]) <= rho)
            })
    }

    #[test]
    fn straight_wire_meets_the_die_at_the_home_angle() {
        // Wire centre line tangent to the 10.8 mm circle at (R, 0), running along y.
        let r = 10.8e-3;
        let segs = [[Vec2::new(r, -0.1), Vec2::new(r, 0.1)]];
        let rho = 6.5e-3 + 0.8e-3;
        let c = 23.5e-3;
        // The die turns clockwise relative to the wire: contact at acos((R + ρ)/c).
        let u = first_contact(c, 0.0, -1.0, 1.5, &segs, rho).unwrap();
        assert!((u - ((r + rho) / c).acos()).abs() < 1e-12);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, rng_seed: proptest::test_runner::RngSeed::Fixed(3), ..ProptestConfig::default() })]
        #[test]
        fn analytic_contact_agrees_with_a_fine_sweep(
            pts in proptest::collection::vec((-0.04f64..0.04, -0.04f64..0.04), 2..6),
            a0 in -3.0f64..3.0,
            ccw in any::<bool>(),
        ) {
            let segs: Vec<[Vec2; 2]> = pts.windows(2)
                .map(|w| [Vec2::new(w[0].0, w[0].1), Vec2::new(w[1].0, w[1].1)]).collect();
            let (c, rho, max) = (0.0235, 0.0073, 6.0);
            let dir = if ccw { 1.0 } else { -1.0 };
            let exact = first_contact(c, a0, dir, max, &segs, rho);
            let sampled = brute(c, a0, dir, max, &segs, rho);
            match (exact, sampled) {
                (Some(e), Some(s)) => prop_assert!((e - s).abs() < 1e-4, "{} vs {}", e, s),
                (None, None) => {}
                // A graze shorter than the sweep's step can be missed by sampling only.
                (Some(_), None) => {}
                (None, Some(s)) => prop_assert!(false, "analytic missed a contact at {}", s),
            }
        }
    }
}
