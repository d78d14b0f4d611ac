//! The minimax fit against RDP on one curve: bends and the wire's deviation side by
//! side, with RDP asked twice — at the tolerance (its polyline within it) and at the
//! loosest tolerance that puts its *wire* within it, which is the fair comparison.

use super::{FitMethod, FitOptions};
use crate::bend::{BendParams, bend_set_from_curve};
use crate::shape::Curve;
use std::time::Instant;

/// Bends and the wire's deviation outside sharp corners (m) of one fit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    pub bends: usize,
    pub wire: f64,
    pub seconds: f64,
}

#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    pub minimax: Option<Outcome>,
    /// RDP with its polyline within the tolerance.
    pub rdp: Option<Outcome>,
    /// RDP with its wire within the tolerance, and the polyline tolerance that took (m).
    pub rdp_on_wire: Option<(Outcome, f64)>,
}

fn run(curve: &Curve, tolerance: f64, params: &BendParams, method: FitMethod) -> Option<Outcome> {
    let t = Instant::now();
    let options = FitOptions {
        method,
        ..Default::default()
    };
    let fc = bend_set_from_curve(curve, tolerance, params, &options).ok()?;
    Some(Outcome {
        bends: fc.built.bend_set.bends.len(),
        wire: fc.fit.measure.worst(),
        seconds: t.elapsed().as_secs_f64(),
    })
}

/// Both fits of `curve` at `tolerance` (m).
pub fn compare(curve: &Curve, tolerance: f64, params: &BendParams) -> Comparison {
    let minimax = run(curve, tolerance, params, FitMethod::Minimax);
    let rdp = run(curve, tolerance, params, FitMethod::Rdp);
    // RDP's polyline tolerance lowered in 10 % steps until its wire is within.
    let mut rdp_on_wire = None;
    let mut eps = tolerance;
    for _ in 0..40 {
        if let Some(o) = run(curve, eps, params, FitMethod::Rdp)
            && o.wire <= tolerance
        {
            rdp_on_wire = Some((o, eps));
            break;
        }
        eps *= 0.9;
    }
    Comparison {
        minimax,
        rdp,
        rdp_on_wire,
    }
}
