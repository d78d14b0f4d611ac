//! Measuring a bent part: register the plan's expected shape to a scan (centreline
//! points, or a depth camera's one-sided surface cloud with noise and stray points), fit
//! each straight of the part, and read every bend's released angle and rotation off the
//! fitted straights. See docs/calibration.md.
//!
//! Registration is rigid (the part can lie anywhere): principal axes give four starting
//! poses, trimmed point-to-point ICP (Horn's closed-form rotation each step) refines
//! each, the best wins. The straights are then fitted one after another from the held
//! end, each found near where the previous ones' fits put it, so the part's own
//! bend errors (which move the far end by millimetres) do not lose it.

mod cylinder;
mod grid;

pub mod synthetic;

use crate::bend::{BendSet, forward_chain};
use crate::geom::linalg::{best_rotation, principal_axes};
use crate::geom::{Frame, Mat3, Vec3, point_segment_distance};
use crate::{Error, Result};
use grid::Grid;

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ScanKind {
    /// Points on the wire's centre line (a CMM, or scanner software's fitted tube axis).
    Centreline,
    /// Points on the wire's surface, as a depth camera sees it (one side).
    Surface,
}

impl std::fmt::Display for ScanKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            ScanKind::Centreline => "centre-line points",
            ScanKind::Surface => "a surface point cloud",
        })
    }
}

/// One bend as measured (rad; angles are magnitudes, rotations signed).
#[derive(Clone, Debug, PartialEq)]
pub struct BendMeasurement {
    /// 0-based index into the bend set.
    pub bend: usize,
    pub planned: f64,
    pub measured: Option<f64>,
    /// The rotation of this bend's plane from the previous bend's, about the straight
    /// between them, planned and measured.
    pub rotation_planned: Option<f64>,
    pub rotation_measured: Option<f64>,
    /// How far the measured angle may be from the part's (rad, 95 %): from its two
    /// straights' lengths and their points' scatter about the fitted axes.
    pub uncertainty: Option<f64>,
    /// The uncertainty is above [`UNSURE`]: the angle is not to be trusted (nor used
    /// for calibration) without a better scan.
    pub unsure: bool,
    /// Why a bend could not be measured.
    pub why_not: Option<String>,
}

/// A measured angle less certain than this (95 %) is flagged (rad).
pub const UNSURE: f64 = 0.5 * std::f64::consts::PI / 180.0;

impl BendMeasurement {
    fn unmeasured(bend: usize, planned: f64, why: String) -> BendMeasurement {
        BendMeasurement {
            bend,
            planned,
            measured: None,
            rotation_planned: None,
            rotation_measured: None,
            uncertainty: None,
            unsure: false,
            why_not: Some(why),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Measured {
    /// Wire coordinates → scan coordinates.
    pub pose: Frame,
    pub kind: ScanKind,
    pub bends: Vec<BendMeasurement>,
    /// Scan points within 5 mm of the registered shape, their largest and RMS distance
    /// from it (m; for a surface cloud, from the wire's surface).
    pub deviation_max: f64,
    pub deviation_rms: f64,
    pub used_points: usize,
    pub stray_points: usize,
    /// The share of the scan's points the registered shape explains (within 5 mm).
    pub explained: f64,
}

/// Fewer of the scan's points than this near the registered shape, and the
/// registration has failed.
const EXPLAINED: f64 = 0.5;

/// Model points along the expected shape (m).
const MODEL_SPACING: f64 = 0.5e-3;
/// ICP iterations from each start, and in all for the best one (it settles after
/// `COARSE`: sliding along a long straight converges slowly).
const COARSE: usize = 30;
/// ICP iterations every one of the 24 starts gets before the four best go on.
const SCREEN: usize = 6;
const ITERATIONS: usize = 120;
/// Scan points used for registration.
const REGISTRATION_POINTS: usize = 1500;
/// Scan points farther than this from the registered shape are strays (m).
const STRAY: f64 = 5e-3;
/// Points up to this far from a straight's predicted line (beyond the wire's radius)
/// are fitted to it (m).
const ASSIGN: f64 = 1.5e-3;
/// Fewest points a straight's fit needs.
const MIN_POINTS: usize = 12;

struct Straight {
    a: Vec3,
    b: Vec3,
}

pub fn measure(set: &BendSet, scan: &[Vec3], kind: Option<ScanKind>) -> Result<Measured> {
    if scan.len() < 3 * MIN_POINTS {
        return Err(Error::Invalid(format!(
            "the scan has {} points; a measurement needs at least {}",
            scan.len(),
            3 * MIN_POINTS
        )));
    }
    let chain = forward_chain(set);
    let length = chain.length();
    let n_model = (length / MODEL_SPACING).ceil() as usize;
    let model: Vec<Vec3> = (0..=n_model)
        .map(|k| chain.frame_at(length * k as f64 / n_model as f64).pos)
        .collect();
    let d = set.wire_diameter;
    check_scale(&model, scan)?;
    let grid = Grid::new(model.clone(), 2e-3);
    let (to_wire, points, explained) = register(&grid, &model, scan)?;
    let (straights, before, after) = expected_straights(set, &chain);
    let (mut residuals, fitted, assigned) = fit_straights(&straights, &points, d);
    // Which kind of scan: centre-line points lie on their straight's fitted line,
    // surface points about a wire radius off it.
    residuals.sort_by(f64::total_cmp);
    let median = residuals.get(residuals.len() / 2).copied().unwrap_or(0.0);
    let kind = kind.unwrap_or(if median > 0.25 * d {
        ScanKind::Surface
    } else {
        ScanKind::Centreline
    });
    let offset = match kind {
        ScanKind::Centreline => 0.0,
        ScanKind::Surface => d / 2.0,
    };
    let (mut worst, mut sum2, mut used) = (0.0f64, 0.0, 0usize);
    for &p in &points {
        if let Some((_, dist)) = grid.nearest(p, STRAY) {
            let e = (dist - offset).abs();
            worst = worst.max(e);
            sum2 += e * e;
            used += 1;
        }
    }
    // Each straight's axis, a cylinder's for a surface cloud (its points lie a radius in
    // front of the axis, on the side the camera saw), with its direction's spread.
    let axes: Vec<Option<cylinder::AxisFit>> = fitted
        .iter()
        .zip(&assigned)
        .map(|(line, mine)| {
            let (c, u) = (*line)?;
            let fit = cylinder::axis_fit(mine, (c, u), offset)?;
            let dir = if fit.dir.dot(u) < 0.0 {
                -fit.dir
            } else {
                fit.dir
            };
            Some(cylinder::AxisFit { dir, ..fit })
        })
        .collect();
    let bends = (0..set.bends.len())
        .map(|i| bend_from_axes(set, i, (&before, &after), &axes, &straights))
        .collect();
    Ok(Measured {
        pose: to_wire.inverse(),
        kind,
        bends,
        deviation_max: worst,
        deviation_rms: if used > 0 {
            (sum2 / used as f64).sqrt()
        } else {
            0.0
        },
        used_points: used,
        stray_points: points.len() - used,
        explained,
    })
}

/// Registration: the frame taking scan points to wire coordinates, the scan in them,
/// and the share of its points the planned shape explains. Tried from each of the 24
/// ways the principal axes can be matched (a part's axes of similar spread swap
/// between scans).
fn register(grid: &Grid, model: &[Vec3], scan: &[Vec3]) -> Result<(Frame, Vec<Vec3>, f64)> {
    let stride = (scan.len() / REGISTRATION_POINTS).max(1);
    let sample: Vec<Vec3> = scan.iter().step_by(stride).copied().collect();
    let (cm, rm, _) = principal_axes(model);
    let (cs, rs, _) = principal_axes(&sample);
    let size = model.iter().map(|p| p.distance(cm)).fold(0.0, f64::max);
    // A few iterations from every start pick the four most promising, which are
    // carried through the coarse stage; the best of those is settled.
    let mut starts: Vec<(f64, Frame)> = axis_matchings()
        .into_iter()
        .map(|f| {
            // Wire → scan: cm ↦ cs, model axes ↦ scan axes (up to the matching).
            let rot = proper(rs * f * rm.transpose());
            let pose = Frame::new(rot, cs - rot * cm);
            icp(grid, &sample, pose.inverse(), size, 0..SCREEN)
        })
        .collect();
    starts.sort_by(|a, b| a.0.total_cmp(&b.0));
    let coarse = starts
        .into_iter()
        .take(4)
        .map(|(_, pose)| icp(grid, &sample, pose, size, SCREEN..COARSE))
        .min_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, pose)| pose)
        .expect("24 starts");
    let (_, to_wire) = icp(grid, &sample, coarse, size, COARSE..ITERATIONS);
    let points: Vec<Vec3> = scan.iter().map(|&p| to_wire.point(p)).collect();
    let explained = points
        .iter()
        .filter(|&&p| grid.nearest(p, STRAY).is_some())
        .count() as f64
        / points.len() as f64;
    if explained < EXPLAINED {
        return Err(Error::Invalid(format!(
            "registration failed: the best of 24 starting poses puts only {:.0} % of the scan's points within {:.0} mm of the planned shape; is this scan of this part (and in its units)?",
            explained * 100.0,
            STRAY * 1e3
        )));
    }
    Ok((to_wire, points, explained))
}

/// The expected straights, and per bend the straight before and after it.
#[allow(clippy::type_complexity)]
fn expected_straights(
    set: &BendSet,
    chain: &crate::geom::Chain,
) -> (Vec<Straight>, Vec<Option<usize>>, Vec<Option<usize>>) {
    let mut straights: Vec<Straight> = Vec::new();
    let mut before = vec![None; set.bends.len()];
    let mut after = vec![None; set.bends.len()];
    for piece in &chain.pieces {
        if piece.screw.is_some() {
            continue;
        }
        let (s0, s1) = (piece.s0, piece.s0 + piece.length);
        let k = straights.len();
        for (i, b) in set.bends.iter().enumerate() {
            if (b.s - s1).abs() < 1e-9 {
                before[i] = Some(k);
            }
            if (set.arc_end(i) - s0).abs() < 1e-9 {
                after[i] = Some(k);
            }
        }
        straights.push(Straight {
            a: piece.start.pos,
            b: piece.end_frame().pos,
        });
    }
    (straights, before, after)
}

/// The straights fitted from the held end on, each where the earlier fits predict it:
/// the points' distances from their lines, each straight's line and its points.
#[allow(clippy::type_complexity)]
fn fit_straights(
    straights: &[Straight],
    points: &[Vec3],
    d: f64,
) -> (Vec<f64>, Vec<Option<(Vec3, Vec3)>>, Vec<Vec<Vec3>>) {
    let mut correction = Frame::IDENTITY;
    let mut residuals: Vec<f64> = Vec::new();
    let mut fitted: Vec<Option<(Vec3, Vec3)>> = Vec::with_capacity(straights.len());
    let mut assigned: Vec<Vec<Vec3>> = Vec::with_capacity(straights.len());
    for st in straights {
        let len = st.a.distance(st.b);
        let trim = (2e-3 + d).min(0.25 * len);
        let dir0 = (st.b - st.a).normalize_or_zero();
        let (a, b) = (
            correction.point(st.a + dir0 * trim),
            correction.point(st.b - dir0 * trim),
        );
        let reach = ASSIGN + d;
        let mine: Vec<Vec3> = if len - 2.0 * trim < 1e-3 {
            Vec::new()
        } else {
            points
                .iter()
                .copied()
                .filter(|&p| point_segment_distance(p, a, b) <= reach)
                .collect()
        };
        let Some((centre, u)) = fit_line(&mine) else {
            fitted.push(None);
            assigned.push(Vec::new());
            continue;
        };
        residuals.extend(
            mine.iter()
                .map(|&p| (p - centre - u * (p - centre).dot(u)).length()),
        );
        let predicted = (b - a).normalize();
        let u = if u.dot(predicted) < 0.0 { -u } else { u };
        // Move the prediction of what follows onto this fit.
        let mid = (a + b) * 0.5;
        let on_line = centre + u * (mid - centre).dot(u);
        let turn = rotation_between(predicted, u);
        let step = Frame::from_translation(on_line)
            .then(&Frame::from_rotation(turn))
            .then(&Frame::from_translation(-mid));
        correction = step.then(&correction);
        fitted.push(Some((centre, u)));
        assigned.push(mine);
    }
    (residuals, fitted, assigned)
}

/// Bend `i` measured from the fitted axes of the straights on either side (`sides`:
/// per bend, the straight before and after it), with the plane's rotation from the
/// previous bend's, planned and measured.
fn bend_from_axes(
    set: &BendSet,
    i: usize,
    (before, after): (&[Option<usize>], &[Option<usize>]),
    axes: &[Option<cylinder::AxisFit>],
    straights: &[Straight],
) -> BendMeasurement {
    let expected_dir = |k: usize| (straights[k].b - straights[k].a).normalize();
    let measured_dir = |k: usize| axes[k].map(|a| a.dir);
    let planned = set.bends[i].angle.abs();
    let (Some(kb), Some(ka)) = (before[i], after[i]) else {
        return BendMeasurement::unmeasured(
            i,
            planned,
            "no straight on one side (the arcs touch)".into(),
        );
    };
    let (Some(ub), Some(ua)) = (measured_dir(kb), measured_dir(ka)) else {
        return BendMeasurement::unmeasured(
            i,
            planned,
            format!(
                "a straight next to it is too short or too thinly scanned (fewer than {MIN_POINTS} points)"
            ),
        );
    };
    let measured = ub.cross(ua).length().atan2(ub.dot(ua));
    let spread = |k: usize| axes[k].map_or(f64::INFINITY, |a| a.sigma);
    let uncertainty = 2.0 * spread(kb).hypot(spread(ka));
    // The plane's rotation from the previous bend's, about the straight between.
    let rotation = |dir: &dyn Fn(usize) -> Option<Vec3>| -> Option<f64> {
        let prev = i.checked_sub(1)?;
        let (pb, pa) = (before[prev]?, after[prev]?);
        if pa != kb {
            return None;
        }
        let (u0, u1, u2) = (dir(pb)?, dir(kb)?, dir(ka)?);
        let (n0, n1) = (u0.cross(u1), u1.cross(u2));
        if n0.length() < 1e-6 || n1.length() < 1e-6 {
            return None;
        }
        Some(n0.cross(n1).dot(u1.normalize()).atan2(n0.dot(n1)))
    };
    BendMeasurement {
        bend: i,
        planned,
        measured: Some(measured),
        rotation_planned: rotation(&|k| Some(expected_dir(k))),
        rotation_measured: rotation(&measured_dir),
        uncertainty: Some(uncertainty),
        // An infinite or NaN uncertainty is unsure too.
        unsure: uncertainty.is_nan() || uncertainty > UNSURE,
        why_not: None,
    }
}

/// A scan whose size is far from the plan's was read in other units: refused with the
/// likely cause, rather than measured as no bends.
fn check_scale(model: &[Vec3], scan: &[Vec3]) -> Result<()> {
    let extent = |p: &[Vec3]| {
        let (lo, hi) = p.iter().fold(
            (Vec3::splat(f64::INFINITY), Vec3::splat(f64::NEG_INFINITY)),
            |(lo, hi), &q| (lo.min(q), hi.max(q)),
        );
        (hi - lo).length()
    };
    let (part, seen) = (extent(model), extent(scan));
    let ratio = seen / part;
    if ratio.is_finite() && (0.1..=10.0).contains(&ratio) {
        return Ok(());
    }
    let hint = if ratio < 0.1 {
        if (ratio * 1000.0 - 1.0).abs() < 0.9 {
            " (1000× smaller: was it written in metres? give --units m)".to_string()
        } else if (ratio * 25.4 - 1.0).abs() < 0.9 {
            " (25× smaller: was it written in inches? give --units in)".to_string()
        } else {
            String::new()
        }
    } else if (ratio / 1000.0 - 1.0).abs() < 0.9 {
        " (1000× larger: was it written in micrometres, or read with the wrong --units?)".into()
    } else {
        String::new()
    };
    Err(Error::Invalid(format!(
        "the scan spans {:.3} mm, the planned part {:.1} mm: not the same size{hint}",
        seen * 1e3,
        part * 1e3
    )))
}

/// The 24 proper ways to match one set of principal axes onto another: each
/// permutation of the axes with the signs that keep it a rotation.
fn axis_matchings() -> Vec<Mat3> {
    let mut out = Vec::new();
    for perm in [
        [0, 1, 2],
        [0, 2, 1],
        [1, 0, 2],
        [1, 2, 0],
        [2, 0, 1],
        [2, 1, 0],
    ] {
        for signs in 0..8u8 {
            let col = |i: usize| {
                let mut v = [0.0; 3];
                v[perm[i]] = if signs & (1 << i) == 0 { 1.0 } else { -1.0 };
                Vec3::from_array(v)
            };
            let m = Mat3::from_cols(col(0), col(1), col(2));
            if m.determinant() > 0.0 {
                out.push(m);
            }
        }
    }
    out
}

/// The nearest proper rotation to `m` (principal axes may come as a reflection).
fn proper(m: Mat3) -> Mat3 {
    if m.determinant() < 0.0 {
        Mat3::from_cols(m.x_axis, m.y_axis, -m.z_axis)
    } else {
        m
    }
}

/// The smallest rotation taking unit `a` to unit `b`.
fn rotation_between(a: Vec3, b: Vec3) -> Mat3 {
    let axis = a.cross(b);
    let s = axis.length();
    if s < 1e-12 {
        return Mat3::IDENTITY;
    }
    crate::geom::rotation(axis / s, s.atan2(a.dot(b)))
}

/// Trimmed ICP of scan points onto the model grid, from `start` (scan → wire); returns
/// the trimmed mean distance and the refined pose.
fn icp(
    grid: &Grid,
    sample: &[Vec3],
    start: Frame,
    size: f64,
    iterations: std::ops::Range<usize>,
) -> (f64, Frame) {
    let mut pose = start;
    let mut score = f64::INFINITY;
    for it in iterations {
        // Wide at first (the principal axes may be off), down to a few millimetres;
        // then, near the answer, nearly every point within 2.5 mm counts, so features a
        // trimmed match could drop (the ends of long straights) hold the pose.
        let settled = it >= COARSE;
        let reach = if settled {
            2.5e-3
        } else {
            (size * 0.5 * (1.0 - it as f64 / 12.0)).max(4e-3)
        };
        let mut pairs: Vec<(Vec3, Vec3, f64)> = sample
            .iter()
            .filter_map(|&q| {
                let p = pose.point(q);
                grid.nearest(p, reach)
                    .map(|(i, dist)| (p, grid.points[i], dist))
            })
            .collect();
        if pairs.len() < 10 {
            return (f64::INFINITY, pose);
        }
        pairs.sort_by(|a, b| a.2.total_cmp(&b.2));
        let keep = if settled { 19 } else { 16 };
        pairs.truncate((pairs.len() * keep / 20).max(10));
        let now = pairs.iter().map(|p| p.2).sum::<f64>() / pairs.len() as f64;
        // Unmatched points count against a pose, so a pose matching few points loses.
        let coverage = pairs.len() as f64 / (sample.len() as f64 * 0.8);
        let candidate = now / coverage.clamp(1e-3, 1.0);
        let n = pairs.len() as f64;
        let cp = pairs.iter().map(|p| p.0).fold(Vec3::ZERO, |a, b| a + b) / n;
        let cq = pairs.iter().map(|p| p.1).fold(Vec3::ZERO, |a, b| a + b) / n;
        let centred: Vec<(Vec3, Vec3, f64)> =
            pairs.iter().map(|p| (p.0 - cp, p.1 - cq, 1.0)).collect();
        let r = best_rotation(&centred);
        let delta = Frame::new(r, cq - r * cp);
        pose = delta.then(&pose);
        let moved = (r - Mat3::IDENTITY)
            .to_cols_array()
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max)
            + (cq - r * cp).length() / size.max(1e-6);
        score = candidate;
        if settled && moved < 1e-10 {
            break;
        }
    }
    (score, pose)
}

/// A line through `points`, robust to strays: principal axis, then twice more through
/// the points within three robust deviations of it. `None` with too few points.
fn fit_line(points: &[Vec3]) -> Option<(Vec3, Vec3)> {
    if points.len() < MIN_POINTS {
        return None;
    }
    let mut kept: Vec<Vec3> = points.to_vec();
    let mut line = None;
    for _ in 0..3 {
        let (c, axes, _) = principal_axes(&kept);
        let u = axes.x_axis.normalize();
        line = Some((c, u));
        let mut r: Vec<f64> = points
            .iter()
            .map(|&p| (p - c - u * (p - c).dot(u)).length())
            .collect();
        let mut sorted = r.clone();
        sorted.sort_by(f64::total_cmp);
        let med = sorted[sorted.len() / 2];
        let cut = (3.0 * med).max(0.05e-3);
        let next: Vec<Vec3> = points
            .iter()
            .zip(r.iter_mut())
            .filter(|(_, r)| **r <= cut)
            .map(|(p, _)| *p)
            .collect();
        if next.len() < MIN_POINTS {
            break;
        }
        kept = next;
    }
    line
}
