//! CAD input: SVG, DXF and STEP files written by other programs (tests/data/cad,
//! make_fixtures.py) read as the CAD program drew them. Each is compared with the same
//! part written as dense points from its analytic definition: the geometry point for
//! point, and for parts drawn as straights, corners and arcs of the released radius the
//! bend set itself.
mod common;
use common::{default_params, stderr, stdout, temp_file, wirebend};
use wirebend::bend::{BendSet, FitOptions, bend_set_from_curve, forward_chain};
use wirebend::geom::{PolylineDistance, Vec3};
use wirebend::shape::{Curve, Pick, read_curve_picked};

fn data(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data/cad")
        .join(name)
}

fn read(name: &str, pick: &Pick) -> Curve {
    read_curve_picked(&data(name), None, pick).unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn bends(curve: &Curve) -> BendSet {
    let params = default_params();
    bend_set_from_curve(curve, 1e-3, &params, &FitOptions::default())
        .unwrap_or_else(|e| panic!("{}: {e}", curve.source))
        .built
        .bend_set
}

/// Largest distance (m) of either polyline's points from the other polyline.
fn two_sided(a: &[Vec3], b: &[Vec3]) -> f64 {
    let (da, db) = (PolylineDistance::new(b), PolylineDistance::new(a));
    let one = a.iter().map(|&p| da.distance(p)).fold(0.0, f64::max);
    let other = b.iter().map(|&p| db.distance(p)).fold(0.0, f64::max);
    one.max(other)
}

const PAIRS: [(&str, &str, Option<&str>); 9] = [
    ("bracket_bulge.dxf", "bracket_bulge.csv", Some("WIRE")),
    ("chair_polyline3d.dxf", "chair_polyline3d.csv", None),
    ("s_spline.dxf", "s_spline.csv", None),
    ("s_spline_binary.dxf", "s_spline.csv", None),
    ("hook_arc.svg", "hook_arc.csv", None),
    ("frame_polygon.svg", "frame_polygon.csv", None),
    ("bracket_sweep.step", "bracket_sweep.csv", None),
    ("helix_sweep.step", "helix_sweep.csv", None),
    ("curve_bspline.step", "curve_bspline.csv", None),
];

/// How far (m) a CAD file's points may lie from the dense CSV of the same part: SVG
/// coordinates pass through usvg's f32, a few micrometres on a 300 mm page.
fn reading_error(cad: &str) -> f64 {
    if cad.ends_with(".svg") { 10e-6 } else { 1e-6 }
}

#[test]
fn every_cad_file_is_the_part_its_writer_drew() {
    for (cad, csv, layer) in PAIRS {
        let pick = Pick {
            layer: layer.map(String::from),
            ..Pick::default()
        };
        let (a, b) = (read(cad, &pick), read(csv, &Pick::default()));
        let d = two_sided(&a.points, &b.points);
        let bound = reading_error(cad);
        assert!(d < bound, "{cad}: {:.6} mm from {csv}", d * 1e3);
        assert!(
            (a.length() - b.length()).abs() < 2.0 * bound,
            "{cad}: length {} vs {}",
            a.length(),
            b.length()
        );
    }
}

/// Every CAD file plans the same bends as its dense CSV (the same count, angles ±0.1°,
/// feeds ±0.1 mm), and the part planned from each lies as close to the other file's
/// curve as to its own.
#[test]
fn cad_files_plan_the_bends_of_their_dense_points() {
    for (cad, csv, layer) in PAIRS {
        let pick = Pick {
            layer: layer.map(String::from),
            ..Pick::default()
        };
        let (from_cad, from_csv) = (read(cad, &pick), read(csv, &Pick::default()));
        let (a, b) = (bends(&from_cad), bends(&from_csv));
        assert_eq!(a.bends.len(), b.bends.len(), "{cad}");
        // As close to the other file's curve as to its own (sharp corners are cut by
        // the bend radius, so not within the tolerance everywhere).
        for (set, own, other) in [(&a, &from_cad, &from_csv), (&b, &from_csv, &from_cad)] {
            let (part, _) = wirebend::bend::part_of(set, &forward_chain(set), 0.05e-3);
            let (to_own, to_other) = (
                two_sided(&part, &own.points),
                two_sided(&part, &other.points),
            );
            assert!(
                (to_other - to_own).abs() < reading_error(cad),
                "{cad}: the part of {} is {:.4} mm from it and {:.4} mm from {}",
                own.source,
                to_own * 1e3,
                to_other * 1e3,
                other.source
            );
        }
        for (i, (x, y)) in a.bends.iter().zip(&b.bends).enumerate() {
            assert!(
                (x.angle - y.angle).abs().to_degrees() < 0.1,
                "{cad} bend {}: {} vs {}",
                i + 1,
                x.angle.to_degrees(),
                y.angle.to_degrees()
            );
            assert!(
                (x.s - y.s).abs() < 0.1e-3,
                "{cad} bend {}: feed {} vs {}",
                i + 1,
                x.s,
                y.s
            );
        }
    }
}

/// The STEP bracket, swept with tori of the released radius: exactly one 90° bend per
/// torus, the part within 0.05 mm of the drawing both ways.
#[test]
fn the_step_bracket_gives_exactly_its_bends() {
    let curve = read("bracket_sweep.step", &Pick::default());
    assert!((curve.wire_diameter.unwrap() - 1.6e-3).abs() < 1e-12);
    let params = default_params();
    let fc = bend_set_from_curve(&curve, 1e-3, &params, &FitOptions::default()).unwrap();
    let set = &fc.built.bend_set;
    assert_eq!(set.bends.len(), 3);
    for b in &set.bends {
        assert!(
            (b.angle.to_degrees() - 90.0).abs() < 1e-3,
            "{}",
            b.angle.to_degrees()
        );
    }
    assert!(
        fc.fit.measure.worst() < 0.05e-3,
        "{}",
        fc.fit.measure.worst()
    );
    // Feeds from the drawing: legs of 60, 50, 40 and 50 mm less the setbacks R'.
    let r = params.bend_radius * set.bends[0].commanded / set.bends[0].angle;
    let arc = r * std::f64::consts::FRAC_PI_2;
    let expected_first = params.grip_allowance + 60e-3 - r;
    assert!(
        (set.bends[0].s - expected_first).abs() < 1e-6,
        "{} vs {expected_first}",
        set.bends[0].s
    );
    assert!((set.bends[1].s - set.bends[0].s - arc - (50e-3 - 2.0 * r)).abs() < 1e-6);
}

#[test]
fn a_disconnected_drawing_names_its_entities_and_layers() {
    let out = wirebend(&["bendset", data("bracket_bulge.dxf").to_str().unwrap()]);
    assert!(!out.status.success());
    let err = stderr(&out);
    assert!(
        err.contains("LINE (handle 30, line 2091) is not connected"),
        "{err}"
    );
    assert!(
        err.contains("--layer NAME; its layers: WIRE, DIMENSIONS"),
        "{err}"
    );
    let out = wirebend(&[
        "bendset",
        data("bracket_bulge.dxf").to_str().unwrap(),
        "--layer",
        "NOPE",
    ]);
    assert!(
        stderr(&out).contains("has nothing on layer \"NOPE\"; its layers: WIRE, DIMENSIONS"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn unsupported_entities_are_refused_with_their_handle_and_line() {
    let file = data("with_text.dxf");
    let out = wirebend(&["bendset", file.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = stderr(&out);
    let handle = err
        .split("TEXT (handle ")
        .nth(1)
        .and_then(|r| r.split(',').next())
        .unwrap_or_else(|| panic!("{err}"));
    // The line of its handle's group code 5.
    let text = std::fs::read_to_string(&file).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let line = (0..lines.len() - 1)
        .find(|&i| lines[i].trim() == "5" && lines[i + 1].trim() == handle)
        .unwrap()
        + 1;
    assert!(
        err.contains(&format!(
            "TEXT (handle {handle}, line {line}) is not a wire entity wirebend reads"
        )),
        "{err}"
    );
}

#[test]
fn an_svg_gap_and_a_missing_id_are_refused() {
    let gap = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="100mm" viewBox="0 0 100 100">
<path id="w" d="M 0 0 L 50 0 M 60 0 L 90 0" stroke="black"/></svg>"#;
    let file = temp_file("gap.svg", gap);
    let out = wirebend(&["bendset", file.to_str().unwrap()]);
    assert!(stderr(&out).contains("path \"w\" (line 2) does not start where path \"w\" (line 2) ends: they are 10.000000 apart"), "{}", stderr(&out));
    let out = wirebend(&[
        "bendset",
        data("hook_arc.svg").to_str().unwrap(),
        "--path",
        "nope",
    ]);
    assert!(
        stderr(&out).contains("has no path or shape with id \"nope\"; its paths: hook"),
        "{}",
        stderr(&out)
    );
}

/// A plan from a picked DXF layer records the pick; `check` re-reads the same layer.
#[test]
fn check_rereads_the_picked_layer() {
    let dir = std::env::temp_dir().join(format!("wirebend-cad-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let file = data("bracket_bulge.dxf");
    let out = wirebend(&[
        "plan",
        file.to_str().unwrap(),
        "--layer",
        "WIRE",
        "-o",
        dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let plan = std::fs::read_to_string(dir.join("plan.json")).unwrap();
    assert!(plan.contains("\"dxf_layer\": \"WIRE\""));
    let out = wirebend(&["check", dir.join("plan.json").to_str().unwrap()]);
    assert!(out.status.success(), "{}{}", stdout(&out), stderr(&out));
    assert!(stdout(&out).contains("re-read"), "{}", stdout(&out));
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_step_tube_of_another_diameter_is_not_bent_silently() {
    let out = wirebend(&[
        "bendset",
        data("bracket_sweep.step").to_str().unwrap(),
        "--wire-diameter",
        "2",
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out)
            .contains("models the wire as a 1.600 mm tube but the plan bends 2.000 mm wire"),
        "{}",
        stderr(&out)
    );
}
