//! The fits the planner tries: the curve held by one end and fitted at one tolerance,
//! as the bend set to plan and the plan's record of its input. The held ends of one
//! tolerance are fitted at once, one per core: a fit is pure and most of a refusal's
//! time.

use crate::bend::{BendParams, BendSet, FitOptions, bend_set_from_curve, forward_chain};
use crate::machine::Tooling;
use crate::plan::format::derived::{DESIRED_POINTS, shape_measure, thin};
use crate::plan::format::document::{HeldEnd, Input, arr};
use crate::shape::Curve;
use rayon::prelude::*;
use std::time::Instant;

/// What a fit is asked: the curve, the machine and wire, and the fit's settings.
pub struct FitAsk<'a> {
    pub curve: &'a Curve,
    pub tooling: &'a Tooling,
    pub params: BendParams,
    pub tolerance: f64,
    pub fit: &'a FitOptions,
    /// Make rotations by lifting wherever the lift needed is at most this (rad).
    pub max_lift: Option<f64>,
}

/// One held end's fit: the bend set to plan and the plan's input record.
pub struct Fitted {
    pub set: BendSet,
    pub input: Input,
    /// Every bend is one of the input's sharp corners: a finer fit bends the same.
    pub corners_only: bool,
    /// The fit's own time (s).
    pub seconds: f64,
}

/// The fits of every end in `ends`, in their order, computed side by side.
pub fn fit_ends(ask: &FitAsk, ends: &[HeldEnd]) -> Vec<crate::Result<Fitted>> {
    ends.par_iter().map(|&end| fit_holding(ask, end)).collect()
}

/// The curve fitted holding `end`.
pub fn fit_holding(ask: &FitAsk, end: HeldEnd) -> crate::Result<Fitted> {
    let t = Instant::now();
    let curve = ask.curve;
    let mut oriented = curve.clone();
    if end == HeldEnd::End {
        oriented.points.reverse();
        oriented.lines.reverse();
    }
    let fc = bend_set_from_curve(&oriented, ask.tolerance, &ask.params, ask.fit)?;
    let tight_turns = !fc.fit.radius_change.is_empty();
    let corners_only = fc.fit.corners.len() >= fc.built.bend_set.bends.len();
    let desired = thin(&oriented.points, DESIRED_POINTS);
    let mut notes = fc.notes(&oriented.lines);
    let set = match ask.max_lift {
        Some(max) => {
            let lifted = crate::bend::lift_where_possible(
                fc.built.bend_set.clone(),
                max,
                &ask.tooling.springback,
            )
            .0;
            // A lift moves the wire beyond the bend sideways: keep it only while the
            // part stays within the tolerance.
            let chain = forward_chain(&lifted);
            let m = shape_measure(
                &desired,
                ask.tolerance,
                ask.tooling,
                &lifted,
                &chain,
                ask.params.merge_short,
                tight_turns,
            );
            if m.within() {
                lifted
            } else {
                notes.push(format!(
                    "no rotation is made by lifting: the lifted part would not be within the tolerance ({})",
                    m.problem(&|i| i + 1).unwrap_or_default()
                ));
                fc.built.bend_set.clone()
            }
        }
        None => fc.built.bend_set.clone(),
    };
    let input = Input {
        source: curve.source.clone(),
        units: curve.units,
        point_count: curve.points.len(),
        tolerance: Some(ask.tolerance),
        fit_error: fc.fit.fit_error,
        fit: fc.fit.method,
        held_end: end,
        polyline: fc.built.vertices.iter().map(|&p| arr(p)).collect(),
        desired: desired.iter().map(|&p| arr(p)).collect(),
        merge_short: ask.params.merge_short,
        tight_turns,
        notes,
        svg_path: curve.pick.path.clone(),
        dxf_layer: curve.pick.layer.clone(),
    };
    Ok(Fitted {
        set,
        input,
        corners_only,
        seconds: t.elapsed().as_secs_f64(),
    })
}
