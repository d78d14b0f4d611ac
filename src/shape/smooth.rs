//! Smooth test curves for comparing fits: helices, arcs, ellipses, a wave, splines
//! and letters, densely sampled (m). Each is something people bend and none has a
//! sharp corner, so every bend a fit uses is its own choice.

use super::Curve;
use crate::geom::Vec3;
use std::f64::consts::{PI, TAU};

/// A named curve of `n` + 1 points from `f(t)`, t ∈ [0, 1], in mm.
fn sampled(name: &str, n: usize, f: impl Fn(f64) -> [f64; 3]) -> (String, Vec<Vec3>) {
    let points = (0..=n)
        .map(|i| {
            let p = f(i as f64 / n as f64);
            Vec3::new(p[0], p[1], p[2]) * 1e-3
        })
        .collect();
    (name.to_string(), points)
}

/// A uniform Catmull–Rom spline through `knots` (mm), `per` points per span.
fn catmull_rom(name: &str, knots: &[[f64; 3]], per: usize) -> (String, Vec<Vec3>) {
    let k: Vec<Vec3> = knots.iter().map(|p| Vec3::new(p[0], p[1], p[2])).collect();
    let at = |i: isize| k[i.clamp(0, k.len() as isize - 1) as usize];
    let mut points = Vec::new();
    for s in 0..k.len() - 1 {
        let (p0, p1, p2, p3) = (
            at(s as isize - 1),
            at(s as isize),
            at(s as isize + 1),
            at(s as isize + 2),
        );
        let last = if s + 2 == k.len() { per + 1 } else { per };
        for j in 0..last {
            let t = j as f64 / per as f64;
            let (t2, t3) = (t * t, t * t * t);
            let p = (p1 * 2.0
                + (p2 - p0) * t
                + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * t2
                + (p1 * 3.0 - p0 - p2 * 3.0 + p3) * t3)
                * 0.5;
            points.push(p * 1e-3);
        }
    }
    (name.to_string(), points)
}

/// The smooth curves `bench fit` and the fit's tests compare RDP and the minimax fit
/// on, each with `n` + 1 points (about; splines have their own density).
pub fn smooth_test_curves(n: usize) -> Vec<(String, Vec<Vec3>)> {
    let helix = |r: f64, pitch: f64, turns: f64| {
        move |t: f64| {
            let a = t * turns * TAU;
            [r * a.cos(), r * a.sin(), pitch * a / TAU]
        }
    };
    let per = (n / 8).max(8);
    vec![
        sampled("helix r15 p12 1.5 turns", n, helix(15.0, 12.0, 1.5)),
        sampled("helix r25 p20 1 turn", n, helix(25.0, 20.0, 1.0)),
        sampled("helix r30 p15 2 turns", n, helix(30.0, 15.0, 2.0)),
        sampled("arc r40 180°", n, |t| {
            let a = t * PI;
            [40.0 * a.cos(), 40.0 * a.sin(), 0.0]
        }),
        sampled("arc r20 270°", n, |t| {
            let a = t * 1.5 * PI;
            [20.0 * a.cos(), 20.0 * a.sin(), 0.0]
        }),
        sampled("half ellipse 50×40 arch", n, |t| {
            let a = t * PI;
            [25.0 * a.cos(), 40.0 * a.sin(), 0.0]
        }),
        sampled("half ellipse 100×40", n, |t| {
            let a = t * PI;
            [50.0 * a.cos(), 40.0 * a.sin(), 0.0]
        }),
        sampled("sine wave a10 λ60 ×2", n, |t| {
            let x = t * 120.0;
            [x, 10.0 * (x / 60.0 * TAU).sin(), 0.0]
        }),
        sampled("spiral r20→40 1 turn", n, |t| {
            let a = t * TAU;
            let r = 20.0 + 20.0 * t;
            [r * a.cos(), r * a.sin(), 0.0]
        }),
        sampled("letter S r20", n, |t| {
            // Two 270° arcs of radius 20 mm joined where their tangents agree.
            let a = t * 3.0 * PI;
            if a < 1.5 * PI {
                [20.0 * a.cos(), 20.0 + 20.0 * a.sin(), 0.0]
            } else {
                let b = 0.5 * PI - (a - 1.5 * PI);
                [20.0 * b.cos(), -20.0 + 20.0 * b.sin(), 0.0]
            }
        }),
        catmull_rom(
            "3D spline through 6 points",
            &[
                [0.0, 0.0, 0.0],
                [40.0, 10.0, 0.0],
                [70.0, 40.0, 15.0],
                [60.0, 80.0, 30.0],
                [20.0, 90.0, 40.0],
                [0.0, 60.0, 55.0],
            ],
            per,
        ),
        catmull_rom(
            "planar spline wave",
            &[
                [0.0, 0.0, 0.0],
                [30.0, 25.0, 0.0],
                [60.0, 0.0, 0.0],
                [90.0, -30.0, 0.0],
                [130.0, 0.0, 0.0],
            ],
            per,
        ),
    ]
}

/// A test curve as a `Curve` (as if read from a file, one point per line).
pub fn as_curve(name: &str, points: Vec<Vec3>) -> Curve {
    let n = points.len();
    Curve {
        points,
        lines: (1..=n).collect(),
        source: name.to_string(),
        units: super::Units::Mm,
        duplicates_removed: 0,
        planar: false,
        wire_diameter: None,
        picked: None,
        pick: super::Pick::default(),
    }
}
