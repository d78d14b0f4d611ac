//! `--allow-radius-change`: a turn drawn tighter than the wire's radius is made as one
//! bend of the drawn turning; only what the wider radius forces moves, and the part's
//! standing-off is reported and measured here by this test's own sampling.
mod common;
use common::{default_params, stdout, temp_file, wirebend};
use wirebend::bend::fit::released_radius;
use wirebend::bend::{FitOptions, bend_set_from_curve, forward_chain};
use wirebend::geom::{Vec3, point_segment_distance};

/// A leg along +x, a turn of `turn_deg` with radius `r`, a leg, sampled every 0.5 mm
/// (mm, in the xy plane).
fn rounded_corner(turn_deg: f64, r: f64, a: f64, b: f64) -> Vec<[f64; 3]> {
    let t = turn_deg.to_radians();
    let mut p: Vec<[f64; 3]> = (0..=(a / 0.5) as usize)
        .map(|i| [i as f64 * 0.5, 0.0, 0.0])
        .collect();
    let steps = ((r * t) / 0.5).ceil() as usize;
    for k in 1..steps {
        let f = t * k as f64 / steps as f64;
        p.push([a + r * f.sin(), r - r * f.cos(), 0.0]);
    }
    let (ex, ey) = (a + r * t.sin(), r - r * t.cos());
    for i in 0..=(b / 0.5) as usize {
        let s = i as f64 * 0.5;
        p.push([ex + s * t.cos(), ey + s * t.sin(), 0.0]);
    }
    p
}

fn text_of(points: &[[f64; 3]]) -> String {
    points
        .iter()
        .map(|p| format!("{},{},{}\n", p[0], p[1], p[2]))
        .collect()
}

fn curve_of(points: &[[f64; 3]]) -> wirebend::shape::Curve {
    wirebend::shape::parse_curve(&text_of(points), "t.csv", None, false).unwrap()
}

fn allowing() -> FitOptions {
    FitOptions {
        allow_radius_change: true,
        ..Default::default()
    }
}

fn to_polyline(q: Vec3, poly: &[Vec3]) -> f64 {
    poly.windows(2)
        .map(|w| point_segment_distance(q, w[0], w[1]))
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_tight_turn_keeps_its_drawn_turning_and_reports_its_standing_off() {
    let p = default_params();
    for turn in [90.0f64, 120.0, 150.0, 170.0] {
        let drawn = rounded_corner(turn, 4.0, 150.0, 150.0);
        let curve = curve_of(&drawn);
        let refused = bend_set_from_curve(&curve, 1e-3, &p, &Default::default())
            .err()
            .unwrap_or_else(|| panic!("{turn}°: a 4 mm turn must be refused without the flag"))
            .to_string();
        assert!(
            refused.contains("radius of about 4.0") && refused.contains("--allow-radius-change"),
            "{turn}°: {refused}"
        );
        let fc = bend_set_from_curve(&curve, 1e-3, &p, &allowing())
            .unwrap_or_else(|e| panic!("{turn}°: {e}"));
        let bends = &fc.built.bend_set.bends;
        assert_eq!(bends.len(), 1, "{turn}°: {bends:?}");
        assert!(
            (bends[0].angle.to_degrees() - turn).abs() < 0.05,
            "{turn}°: made {:.3}°",
            bends[0].angle.to_degrees()
        );
        assert_eq!(fc.fit.radius_change.len(), 1, "{turn}°");
        // The test's own measure: the part densely, the drawn polyline exactly.
        let set = &fc.built.bend_set;
        let chain = forward_chain(set);
        let (from, to) = (set.grip_allowance, set.stock_length - set.trim_allowance);
        let n = ((to - from) / 0.05e-3).ceil() as usize;
        let part: Vec<Vec3> = (0..=n)
            .map(|k| chain.point_at(from + (to - from) * k as f64 / n as f64))
            .collect();
        let pts = &curve.points;
        let t = turn.to_radians();
        let released = released_radius(&p, t).unwrap();
        let vertex = Vec3::new(150e-3 + 4e-3 * (t / 2.0).tan(), 0.0, 0.0);
        let setback = released * (t / 2.0).tan();
        let mut in_turn: f64 = 0.0;
        let mut legs: f64 = 0.0;
        for q in pts {
            let d = to_polyline(*q, &part);
            if q.distance(vertex) <= setback + 1e-3 {
                in_turn = in_turn.max(d);
            } else {
                legs = legs.max(d);
            }
        }
        for q in part.iter().step_by(10) {
            let d = to_polyline(*q, pts);
            if q.distance(vertex) > setback + 1e-3 {
                legs = legs.max(d);
            }
        }
        // Both arcs touch the same legs: they are farthest apart on the bisector.
        let expected = (released - 4e-3) * (1.0 / (t / 2.0).cos() - 1.0);
        assert!(
            (in_turn - expected).abs() < 0.05e-3,
            "{turn}°: the turn stands off {:.4} mm, expected {:.4} mm",
            in_turn * 1e3,
            expected * 1e3
        );
        let reported = fc.fit.measure.corners[0].cut;
        assert!(
            (reported - in_turn).abs() < 0.02e-3,
            "{turn}°: reported {:.4} mm, measured {:.4} mm",
            reported * 1e3,
            in_turn * 1e3
        );
        assert!(legs <= 1e-3, "{turn}°: the legs moved {:.4} mm", legs * 1e3);
    }
}

#[test]
fn two_tight_turns_in_different_planes_keep_their_turning_and_their_rotation() {
    // Along x, a 4 mm turn to +y, along y, a 4 mm turn to +z, along z (mm).
    let mut drawn: Vec<[f64; 3]> = (0..=120).map(|i| [i as f64 * 0.5, 0.0, 0.0]).collect();
    let arc = |k: usize, n: usize| std::f64::consts::FRAC_PI_2 * k as f64 / n as f64;
    for k in 1..12 {
        let f = arc(k, 12);
        drawn.push([60.0 + 4.0 * f.sin(), 4.0 - 4.0 * f.cos(), 0.0]);
    }
    for i in 0..=120 {
        drawn.push([64.0, 4.0 + i as f64 * 0.5, 0.0]);
    }
    for k in 1..12 {
        let f = arc(k, 12);
        drawn.push([64.0, 64.0 + 4.0 * f.sin(), 4.0 - 4.0 * f.cos()]);
    }
    for i in 0..=120 {
        drawn.push([64.0, 68.0, 4.0 + i as f64 * 0.5]);
    }
    let curve = curve_of(&drawn);
    let fc = bend_set_from_curve(&curve, 1e-3, &default_params(), &allowing()).unwrap();
    let bends = &fc.built.bend_set.bends;
    assert_eq!(bends.len(), 2, "{bends:?}");
    for b in bends {
        assert!((b.angle.to_degrees() - 90.0).abs() < 0.05, "{b:?}");
    }
    assert!(
        (bends[1].rotation.abs().to_degrees() - 90.0).abs() < 0.05,
        "{:?}",
        bends[1]
    );
    assert!(fc.fit.measure.within(), "{:?}", fc.fit.measure);
}

#[test]
fn a_planned_tight_turn_checks_and_the_allowance_cannot_be_removed_unnoticed() {
    let f = temp_file(
        "tight150.csv",
        &text_of(&rounded_corner(150.0, 4.0, 80.0, 60.0)),
    );
    let dir = std::env::temp_dir().join(format!("wirebend-radius-{}", std::process::id()));
    let o = wirebend(&[
        "plan",
        f.to_str().unwrap(),
        "--allow-radius-change",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let out = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{out}");
    assert!(
        out.contains("turns 150.0° with a radius of about 4.00 mm"),
        "{out}"
    );
    assert!(out.contains("made as a bend of the same turning"), "{out}");
    let plan_path = dir.join("plan.json");
    let c = wirebend(&["check", plan_path.to_str().unwrap()]);
    assert_eq!(c.status.code(), Some(0), "{}", stdout(&c));
    let text = std::fs::read_to_string(&plan_path).unwrap();
    assert!(text.contains("\"tight_turns\": true"));
    std::fs::write(
        &plan_path,
        text.replace("\"tight_turns\": true", "\"tight_turns\": false"),
    )
    .unwrap();
    let c = wirebend(&["check", plan_path.to_str().unwrap()]);
    assert_eq!(c.status.code(), Some(2), "{}", stdout(&c));
}

#[test]
fn a_u_turn_tighter_than_the_wire_names_the_length_it_needs() {
    let f = temp_file(
        "tightu.csv",
        &text_of(&rounded_corner(180.0, 5.0, 50.0, 50.0)),
    );
    let o = wirebend(&["bendset", f.to_str().unwrap(), "--allow-radius-change"]);
    let text = format!("{}{}", stdout(&o), String::from_utf8_lossy(&o.stderr));
    assert_ne!(o.status.code(), Some(0), "{text}");
    assert!(
        text.contains("turns 180.0°")
            && text.contains("more than one bend can (175°)")
            && text.contains("drawing gives 10.0")
            && text.contains("that turn 12.9"),
        "{text}"
    );
}
