//! `measure` against scans made from known shapes: centre lines and one-sided surface
//! clouds with noise and strays, at random poses, with known per-bend angle errors.
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use wirebend::bend::{BendSet, bend_set_from_curve};
use wirebend::geom::{Frame, Vec3, rotation};
use wirebend::machine::Tooling;
use wirebend::measure::synthetic::{centreline_scan, surface_scan};
use wirebend::measure::{ScanKind, measure};
use wirebend::shape::read_curve;

fn planned(curve: &str) -> BendSet {
    let tooling = Tooling::default();
    let curve = read_curve(std::path::Path::new(curve), None).unwrap();
    bend_set_from_curve(
        &curve,
        1e-3,
        &tooling.bend_params(0.1, false),
        &Default::default(),
    )
    .unwrap()
    .built
    .bend_set
}

/// The part as bent: each bend off by `errors` (deg), the wound length unchanged.
fn as_bent(set: &BendSet, errors: &[f64]) -> BendSet {
    let mut out = set.clone();
    for (b, e) in out.bends.iter_mut().zip(errors) {
        b.angle += e.to_radians() * b.angle.signum();
    }
    out
}

fn random_pose(rng: &mut impl Rng) -> Frame {
    let axis = Vec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalize();
    Frame::new(
        rotation(axis, rng.random_range(0.0..std::f64::consts::TAU)),
        Vec3::new(
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
            rng.random_range(0.2..0.8),
        ),
    )
}

#[test]
fn bend_angles_come_back_from_centre_lines_and_surface_clouds() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(15);
    for (curve, errors) in [
        ("examples/polygon3d.csv", vec![0.3, -0.8, 1.5, -2.0, 0.6]),
        (
            "examples/parts/chair3d.csv",
            vec![-0.5, 2.0, -1.2, 0.3, 1.0],
        ),
    ] {
        let set = planned(curve);
        let truth = as_bent(&set, &errors);
        for surface in [false, true] {
            let pose = random_pose(&mut rng);
            let scan = if surface {
                let view = Vec3::new(0.3, -0.2, 1.0).normalize();
                surface_scan(&truth, &pose, view, 60_000, 0.1e-3, 0.1, &mut rng)
            } else {
                centreline_scan(&truth, &pose, 0.2e-3, 0.05e-3, &mut rng)
            };
            let m = measure(&set, &scan, None).unwrap();
            let want = if surface {
                ScanKind::Surface
            } else {
                ScanKind::Centreline
            };
            assert_eq!(m.kind, want, "{curve}");
            let limit = if surface { 0.5 } else { 0.2 };
            for (b, e) in m.bends.iter().zip(&errors) {
                let got = b.measured.expect("every bend has straights") - b.planned;
                assert!(
                    (got.to_degrees() - e).abs() < limit,
                    "{curve} surface={surface} bend {}: measured error {:.3}° vs {e}°",
                    b.bend + 1,
                    got.to_degrees()
                );
            }
            // The registration found the pose: the part's straights line up to the
            // angle errors' displacement, far below the part's size.
            assert!(m.deviation_rms < 3e-3, "{} mm", m.deviation_rms * 1e3);
            if surface {
                assert!(m.stray_points > 3000, "{} strays", m.stray_points);
            }
        }
    }
}

#[test]
fn a_perfect_part_registers_onto_its_plan() {
    let set = planned("examples/parts/chair3d.csv");
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    // A random pose, and a quarter turn that once left ICP sliding along the 100 mm
    // grip straight (a trimmed match dropped the features that hold it).
    let quarter = Frame::new(
        rotation(Vec3::Z, -std::f64::consts::FRAC_PI_2),
        Vec3::new(0.1, 0.02, 0.005),
    );
    for pose in [random_pose(&mut rng), quarter] {
        let scan = centreline_scan(&set, &pose, 0.2e-3, 0.0, &mut rng);
        let m = measure(&set, &scan, None).unwrap();
        for p in [Vec3::new(0.01, 0.2, 0.03), Vec3::new(-0.05, 0.0, 0.1)] {
            let err = m.pose.point(p).distance(pose.point(p));
            assert!(
                err < 1e-4,
                "pose off by {} mm; rms {} mm",
                err * 1e3,
                m.deviation_rms * 1e3
            );
        }
        assert!(m.deviation_max < 0.3e-3, "{} mm", m.deviation_max * 1e3);
    }
}

/// Twenty random one-sided views of the chair (visible half-surface, 0.1 mm noise, 10 %
/// strays, each bend off by up to 2°): every bend measured within 0.5°, or flagged with
/// an uncertainty that covers its error.
#[test]
fn one_sided_views_of_the_chair_measure_or_say_how_unsure() {
    let seed = std::env::var("SEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2032);
    let views = std::env::var("VIEWS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(seed);
    let set = planned("examples/parts/chair3d.csv");
    let (mut worst, mut covered, mut bends) = (0.0f64, 0usize, 0usize);
    for view_no in 0..views {
        let errors: Vec<f64> = (0..set.bends.len())
            .map(|_| rng.random_range(-2.0..2.0))
            .collect();
        let truth = as_bent(&set, &errors);
        let view = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        )
        .normalize();
        let pose = random_pose(&mut rng);
        let scan = surface_scan(&truth, &pose, view, 60_000, 0.1e-3, 0.1, &mut rng);
        let m = measure(&set, &scan, None).unwrap();
        assert_eq!(m.kind, ScanKind::Surface);
        for (b, e) in m.bends.iter().zip(&errors) {
            let got = b
                .measured
                .unwrap_or_else(|| panic!("view {view_no} bend {}: {:?}", b.bend + 1, b.why_not));
            let err = ((got - b.planned).to_degrees() - e).abs();
            let u = b.uncertainty.expect("a measured bend has one").to_degrees();
            worst = worst.max(err);
            bends += 1;
            covered += usize::from(err <= u);
            assert!(
                err < 0.5 || (b.unsure && err <= u),
                "view {view_no} bend {}: off by {err:.3}°, uncertainty ±{u:.3}°, unsure {}",
                b.bend + 1,
                b.unsure
            );
        }
    }
    eprintln!("worst {worst:.3}°; the uncertainty covers {covered} of {bends} errors");
    // The uncertainty is a 95 % bound: most errors lie within it.
    assert!(
        covered as f64 >= 0.85 * bends as f64,
        "{covered} of {bends}"
    );
}

/// A scan written in metres but read as millimetres is 1000× too small: refused with
/// the units to give, not measured as a part with no bends.
#[test]
fn a_scan_in_other_units_is_refused_with_the_units_hint() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(3);
    let set = planned("examples/parts/chair3d.csv");
    let scan = centreline_scan(&set, &Frame::IDENTITY, 0.2e-3, 0.05e-3, &mut rng);
    let metres: Vec<Vec3> = scan.iter().map(|p| *p * 1e-3).collect();
    let e = measure(&set, &metres, None).unwrap_err().to_string();
    assert!(e.contains("--units m"), "{e}");
    let inches: Vec<Vec3> = scan.iter().map(|p| *p / 25.4).collect();
    let e = measure(&set, &inches, None).unwrap_err().to_string();
    assert!(e.contains("--units in"), "{e}");
    // A scan of something else entirely: the registration says it failed.
    let other = planned("examples/parts/zigzag10.csv");
    let wrong = centreline_scan(&other, &Frame::IDENTITY, 0.2e-3, 0.05e-3, &mut rng);
    let e = measure(&set, &wrong, None).unwrap_err().to_string();
    assert!(e.contains("registration failed"), "{e}");
}
