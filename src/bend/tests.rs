//! Round trips and known values for the bend set and the forward model.
use super::*;
use crate::geom::{Vec3, point_segment_distance, polyline_length, rotation};
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

const R: f64 = 10.8e-3;

fn params() -> BendParams {
    test_params()
}

/// A polyline from turning angles, rotations about the incoming edge, and the slack each
/// edge has beyond its two setbacks.
fn polyline(turns: &[(f64, f64)], slack: &[f64]) -> Vec<Vec3> {
    let mut dir = Vec3::new(0.3, -0.5, 0.8).normalize();
    let mut normal = dir.any_orthonormal_vector();
    let setback = |k: usize| turns.get(k).map_or(0.0, |t| R * (t.0 / 2.0).tan());
    let mut p = Vec3::new(0.01, 0.02, -0.03);
    let mut pts = vec![p];
    for (k, extra) in slack.iter().enumerate().take(turns.len() + 1) {
        let before = if k == 0 { 0.0 } else { setback(k - 1) };
        let len = before + setback(k) + extra;
        p += dir * len;
        pts.push(p);
        if let Some(&(theta, alpha)) = turns.get(k) {
            normal = rotation(dir, alpha) * normal;
            dir = rotation(normal, theta) * dir;
        }
    }
    pts
}

#[test]
fn square_has_three_right_angles_with_10_8_mm_setback() {
    let mm = |x: f64, y: f64| Vec3::new(x * 1e-3, y * 1e-3, 0.0);
    let pts = [
        mm(0.0, 0.0),
        mm(50.0, 0.0),
        mm(50.0, 50.0),
        mm(0.0, 50.0),
        mm(0.0, 3.0),
    ];
    let built = build_bend_set(&pts, &params(), None).unwrap();
    let set = &built.bend_set;
    assert_eq!(set.bends.len(), 3);
    for (i, b) in set.bends.iter().enumerate() {
        assert!((b.angle - FRAC_PI_2).abs() < 1e-12);
        assert!(b.rotation.abs() < 1e-12);
        let vertex_s = 0.1 + 0.05 * (i as f64 + 1.0) - i as f64 * (2.0 * R - FRAC_PI_2 * R);
        assert!(
            (vertex_s - b.s - 10.8e-3).abs() < 1e-12,
            "setback of bend {i}"
        );
    }
    assert!((set.straight_before(1) - (50e-3 - 2.0 * R)).abs() < 1e-12);
    assert_eq!(set.trim_allowance, 0.0);
}

#[test]
fn polygonal_helix_has_constant_angle_and_rotation() {
    let n = 24;
    let pts: Vec<Vec3> = (0..=n)
        .map(|i| {
            let t = i as f64 * 0.5;
            Vec3::new(0.03 * t.cos(), 0.03 * t.sin(), 0.004 * t)
        })
        .collect();
    let set = build_bend_set(&pts, &params(), None).unwrap().bend_set;
    assert_eq!(set.bends.len(), n - 1);
    let a0 = set.bends[0].angle;
    let r1 = set.bends[1].rotation;
    assert!(r1.abs() > 1e-3, "a helix's bend planes turn");
    for b in &set.bends[1..] {
        assert!((b.angle - a0).abs() < 1e-12);
        assert!((b.rotation - r1).abs() < 1e-12);
    }
}

#[test]
fn short_straight_names_the_bend_and_the_missing_length() {
    // Two 90° bends 15 mm apart need 21.6 mm of straight.
    let mm = |x: f64, y: f64| Vec3::new(x * 1e-3, y * 1e-3, 0.0);
    let pts = [mm(0.0, 0.0), mm(50.0, 0.0), mm(50.0, 15.0), mm(0.0, 15.0)];
    let err = build_bend_set(&pts, &params(), None)
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("bend 1: the straight between this bend and bend 2 is 15.000 mm"),
        "{err}"
    );
    assert!(err.contains("need 21.600 mm (6.600 mm missing)"), "{err}");

    let mut p = params();
    p.merge_short = true;
    // A U-turn merged into one vertex turns 163°, whose setback no straight here holds:
    // still an error with a reason, never a silently different shape.
    let err = build_bend_set(&pts, &p, None).unwrap_err().to_string();
    assert!(err.contains("need 72.000 mm"), "{err}");

    // A short jog between two edges that would meet at (52, 0): merged into one 90° bend.
    let pts = [mm(0.0, 0.0), mm(50.0, 0.0), mm(52.0, 4.0), mm(52.0, 50.0)];
    assert!(build_bend_set(&pts, &params(), None).is_err());
    let built = build_bend_set(&pts, &p, None).unwrap();
    assert_eq!(built.merges.len(), 1);
    assert_eq!((built.merges[0].first, built.merges[0].second), (0, 1));
    assert!(built.merges[0].vertex.distance(mm(52.0, 0.0)) < 1e-12);
    assert_eq!(built.bend_set.bends.len(), 1);
    assert!((built.bend_set.bends[0].angle - FRAC_PI_2).abs() < 1e-12);
}

#[test]
fn short_free_end_gets_a_trim_allowance() {
    let mm = |x: f64, y: f64| Vec3::new(x * 1e-3, y * 1e-3, 0.0);
    let pts = [mm(0.0, 0.0), mm(50.0, 0.0), mm(50.0, 20.0)];
    let set = build_bend_set(&pts, &params(), None).unwrap().bend_set;
    // The free straight is 20 − 10.8 = 9.2 mm; the flange needs 15 mm.
    assert!((set.trim_allowance - 5.8e-3).abs() < 1e-12);
    assert!((set.free_end_length() - 15e-3).abs() < 1e-12);
    let chain = forward_chain(&set);
    assert!((chain.length() - set.stock_length).abs() < 1e-15);
}

#[test]
fn lift_makes_a_helix_with_the_expected_turn() {
    let beta = 0.15f64;
    let theta = 1.2f64;
    let set = BendSet {
        format: BENDSET_FORMAT,
        wire_diameter: 1.6e-3,
        bend_radius: R,
        grip_allowance: 0.05,
        trim_allowance: 0.0,
        stock_length: 0.2,
        start_frame: crate::geom::Frame::IDENTITY,
        bends: vec![Bend {
            s: 0.08,
            angle: theta,
            rotation: 0.0,
            lift: beta,
            commanded: theta,
        }],
    };
    set.validate().unwrap();
    let chain = forward_chain(&set);
    let t_in = chain.frame_at(0.0).y();
    let t_out = chain.frame_at(0.2).y();
    let expected = (beta.cos().powi(2) * theta.cos() + beta.sin().powi(2)).acos();
    assert!((t_in.angle_between(t_out) - expected).abs() < 1e-12);
    assert!((set.arc_length(0) - theta * R / beta.cos()).abs() < 1e-15);
    // Frames stay orthonormal through the helix.
    let f = chain.frame_at(0.09);
    assert!(
        (f.rot.transpose() * f.rot - crate::geom::Mat3::IDENTITY)
            .abs_diff_eq(crate::geom::Mat3::ZERO, 1e-12)
    );
}

#[test]
fn lra_csv_has_a_row_per_bend_and_the_free_end() {
    let mm = |x: f64, y: f64| Vec3::new(x * 1e-3, y * 1e-3, 0.0);
    let pts = [mm(0.0, 0.0), mm(50.0, 0.0), mm(50.0, 50.0), mm(0.0, 50.0)];
    let set = build_bend_set(&pts, &params(), None).unwrap().bend_set;
    let csv = lra_csv(&set);
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 4);
    assert_eq!(
        rows[1],
        "1,139.2000,0.0000,0.0000,90.0000,10.8000,0.0000,139.2000,90.0000"
    );
    assert!(rows[3].starts_with("end,39.2000,"));
    // Compensated (released = 0.955·commanded − 1.2°): the released arc is wider, so
    // the setback and the table's CLR grow by θ_c/θ, and the feed shrinks by as much.
    let law = crate::material::Law::Linear {
        gain: 0.955,
        offset: 1.2f64.to_radians(),
    };
    let compensated = BendParams {
        springback: crate::material::Springback {
            positive: law.clone(),
            negative: law,
        },
        ..params()
    };
    let set = build_bend_set(&pts, &compensated, None).unwrap().bend_set;
    let commanded = (90.0 + 1.2) / 0.955;
    let clr = 10.8 * commanded / 90.0;
    let rows: Vec<String> = lra_csv(&set).lines().map(String::from).collect();
    assert_eq!(
        rows[1],
        format!(
            "1,{:.4},0.0000,0.0000,90.0000,{clr:.4},0.0000,{:.4},{commanded:.4}",
            150.0 - clr,
            150.0 - clr
        )
    );
    let exact = crate::bend::forward_chain(&set);
    // The released shape still has its straights on the polygon's edges.
    let p = exact.point_at(set.bends[1].s - 1e-3);
    assert!((p.x - 0.05).abs() < 1e-12, "{p:?}");
    let json = serde_json::to_string(&set).unwrap();
    let back: BendSet = serde_json::from_str(&json).unwrap();
    assert_eq!(back.bends, set.bends);
}

fn turns_strategy() -> impl Strategy<Value = (Vec<(f64, f64)>, Vec<f64>)> {
    (1usize..8).prop_flat_map(|n| {
        (
            proptest::collection::vec((5f64.to_radians()..160f64.to_radians(), -PI..PI), n),
            proptest::collection::vec(1e-3f64..0.06, n + 1),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(2), ..ProptestConfig::default() })]

    #[test]
    fn curve_to_bends_to_curve_round_trip((turns, slack) in turns_strategy()) {
        let pts = polyline(&turns, &slack);
        let built = build_bend_set(&pts, &params(), None).unwrap();
        let set = &built.bend_set;
        prop_assert_eq!(set.bends.len(), turns.len());
        prop_assert!(built.merges.is_empty());
        set.validate().unwrap();

        // Turning angles and rotations match what the polyline was made from.
        for (k, (b, &(theta, alpha))) in set.bends.iter().zip(&turns).enumerate() {
            prop_assert!((b.angle - theta).abs() < 1e-9);
            if k > 0 {
                prop_assert!(wrap_angle(b.rotation - alpha).abs() < 1e-9, "bend {} rotation {} vs {}", k, b.rotation, alpha);
            }
        }

        let chain = forward_chain(set);
        prop_assert!((chain.length() - set.stock_length).abs() < 1e-12);
        let arcs: f64 = (0..set.bends.len()).map(|i| set.arc_length(i)).sum();
        let straights: f64 = chain.pieces.iter().filter(|p| p.screw.is_none()).map(|p| p.length).sum();
        prop_assert!((arcs + straights - set.stock_length).abs() < 1e-12);

        // Every straight lies on its input edge: piece 2k is the straight on edge k.
        let straights: Vec<_> = chain.pieces.iter().filter(|p| p.screw.is_none()).collect();
        prop_assert_eq!(straights.len(), pts.len() - 1);
        let m = pts.len() - 1;
        for (k, piece) in straights.iter().enumerate() {
            let (a, b) = (pts[k], pts[k + 1]);
            let start = piece.start.pos;
            let end = piece.end_frame().pos;
            let line_dist = |p: Vec3| (p - a).reject_from_normalized((b - a).normalize()).length();
            prop_assert!(line_dist(start) < 1e-9 && line_dist(end) < 1e-9);
            if k > 0 {
                prop_assert!(point_segment_distance(start, a, b) < 1e-9);
            }
            if k < m - 1 {
                prop_assert!(point_segment_distance(end, a, b) < 1e-9);
            }
        }
        // The last input point is on the wire (before any trim allowance).
        let last = *pts.last().unwrap();
        let s_last = set.stock_length - set.trim_allowance;
        prop_assert!(chain.point_at(s_last).distance(last) < 1e-9);

        // Relative and cumulative rotations agree, and the cumulative rotation turns the
        // material frame at each bend onto the polyline's bend axis.
        let cum = set.cumulative_rotations();
        let rel = BendSet::relative_from_cumulative(&cum);
        for (b, r) in set.bends.iter().zip(&rel) {
            prop_assert!(wrap_angle(b.rotation - r).abs() < 1e-12);
        }
        for j in 1..m {
            let axis = (pts[j] - pts[j - 1]).normalize().cross((pts[j + 1] - pts[j]).normalize()).normalize();
            let w = twisted_frame(&chain.frame_at(set.bends[j - 1].s), cum[j - 1], set.bends[j - 1].angle);
            prop_assert!(w.z().distance(axis) < 1e-9);
        }
        // The sampled shape converges on the exact length.
        let sampled = chain.sample_points(1e-7);
        prop_assert!((polyline_length(&sampled) - set.stock_length).abs() < 1e-5);
    }
}
