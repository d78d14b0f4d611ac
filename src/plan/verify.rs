//! `wirebend check`: re-validates a plan from its JSON alone, independently of how it was
//! made. It re-simulates every bend, re-checks every trajectory densely (ten times finer
//! than the planner's 2 mm) for collisions, joint limits and speeds, and re-measures the
//! final shape. Every problem is a violation with a message; nothing panics on bad data.

use super::document::{Plan, Status, vec3};
use super::motion_level::LegKind;
use crate::geom::{Frame, Vec3, deviation};
use crate::machine::Tooling;
use crate::motion::{RrtConfig, edge_steps, lerp};
use crate::robot::{Cell, HandE, HeldWire, Joints};
use crate::sim::Simulator;
use crate::wire::WireState;
use std::time::Duration;

/// Dense re-check resolution: no robot or wire point moves more than this between
/// checks (m).
pub const CHECK_RESOLUTION: f64 = 0.2e-3;
const POSE_TOLERANCE: f64 = 1e-6;

#[derive(Clone, Debug, Default)]
pub struct Report {
    pub violations: Vec<String>,
    /// What was checked, for the summary.
    pub bends_simulated: usize,
    pub motions_checked: usize,
    pub configurations_checked: usize,
    pub deviation_max: f64,
}

/// Parses a plan file's text; the error names the line and column.
pub fn parse(text: &str, source: &str) -> crate::Result<Plan> {
    let plan: Plan = serde_json::from_str(text)
        .map_err(|e| crate::Error::Invalid(format!("{source}: not a wirebend plan: {e}")))?;
    if plan.format != super::document::PLAN_FORMAT {
        return Err(crate::Error::Invalid(format!(
            "{source}: plan format {} is not supported (this wirebend reads format {})",
            plan.format,
            super::document::PLAN_FORMAT
        )));
    }
    Ok(plan)
}

fn frames_close(a: &Frame, b: &Frame) -> bool {
    a.pos.distance(b.pos) < POSE_TOLERANCE
        && (a.rot - b.rot)
            .to_cols_array()
            .iter()
            .all(|x| x.abs() < POSE_TOLERANCE)
}

pub fn verify(plan: &Plan) -> Report {
    let mut r = Report::default();
    let v = &mut r.violations;
    if let Err(e) = plan.machine.check("the plan's machine") {
        v.push(format!("machine: {e}"));
        return r;
    }
    let machine = plan.machine.clone();
    if let Err(e) = plan.cell.check("the plan's cell") {
        v.push(format!("cell: {e}"));
        return r;
    }
    let cell_file = plan.cell.clone();
    let set = &plan.bend_set;
    if let Err(e) = set.validate() {
        v.push(format!("bend set: {e}"));
        return r;
    }
    let n = set.bends.len();
    let tooling = match Tooling::new(machine.clone(), set.wire_diameter) {
        Ok(t) => t,
        Err(e) => {
            v.push(format!("bend set: {e}"));
            return r;
        }
    };
    if let Err(e) = tooling.accepts(set) {
        v.push(format!("bend set: {e}"));
        return r;
    }
    let sim = Simulator::new(tooling);
    let cell = cell_file.build(&machine);
    let gripper = HandE::closed_on(set.wire_diameter);
    let cumulative = set.cumulative_rotations();

    // Bends: re-simulated in the plan's order and direction.
    let mut states = vec![WireState::straight(set)];
    let mut seen = vec![false; n];
    for (k, step) in plan.sequence.iter().enumerate() {
        let label = format!("step {} (bend {})", k + 1, step.bend + 1);
        if step.bend >= n {
            v.push(format!("{label}: no such bend (the set has {n})"));
            return r;
        }
        if std::mem::replace(&mut seen[step.bend], true) {
            v.push(format!("{label}: the bend is made twice"));
        }
        let before = states.last().expect("starts with the straight wire");
        match sim.apply(
            before,
            set,
            step.bend,
            cumulative[step.bend],
            step.direction,
        ) {
            Ok(o) => {
                // After a pull the wire is in the rollers while the punch turns from
                // where it parked to this bend's start.
                let pulled = plan.motions.get(k).is_some_and(|m| m.kind == LegKind::Pull);
                if k > 0 && pulled {
                    let parked = plan.sequence[k - 1].punch_park;
                    if let Err(e) =
                        sim.punch_path_clear(before, &o.placement, parked, o.machine.punch_start)
                    {
                        v.push(format!("{label}: {e}"));
                    }
                }
                let placement = cell.machine_pose.then(&o.placement);
                if !frames_close(&placement, &step.placement) {
                    v.push(format!(
                        "{label}: the recorded placement differs from the simulated one by {:.4} mm",
                        placement.pos.distance(step.placement.pos) * 1e3
                    ));
                }
                for (name, a, b) in [
                    ("plate angle", o.machine.plate_angle, step.plate_angle),
                    ("punch start", o.machine.punch_start, step.punch_start),
                    ("punch end", o.machine.punch_end, step.punch_end),
                ] {
                    if (a - b).abs() > 1e-6 {
                        v.push(format!(
                            "{label}: {name} {:.4}° recorded, {:.4}° simulated",
                            b.to_degrees(),
                            a.to_degrees()
                        ));
                    }
                }
                states.push(o.state);
                r.bends_simulated += 1;
            }
            Err(e) => {
                v.push(format!("{label}: the simulator cannot make it: {e}"));
                return r;
            }
        }
    }
    if plan.status == Status::Planned && plan.sequence.len() != n {
        v.push(format!(
            "the plan is marked planned but makes {} of {n} bends",
            plan.sequence.len()
        ));
    }

    // Motions: continuity, limits, speeds, and a dense collision re-check.
    if plan.status == Status::Planned {
        check_motions(plan, &cell, &gripper, &states, &mut r);
    }

    // The final shape.
    let finished = states.last().expect("at least the straight wire");
    let shape = finished.chain.sample_points(crate::geom::MEASURE_CHORD);
    let desired: Vec<Vec3> = plan.input.desired.iter().map(vec3).collect();
    let dev = deviation(&desired, &shape);
    r.deviation_max = dev.max;
    if (dev.max - plan.final_shape.deviation_max).abs() > 1e-7 {
        r.violations.push(format!(
            "final shape: recorded deviation {:.4} mm, re-measured {:.4} mm",
            plan.final_shape.deviation_max * 1e3,
            dev.max * 1e3
        ));
    }
    // A bend set's desired shape is its own exact forward model: only sampling is allowed.
    let allowed = match plan.input.tolerance {
        Some(t) => t + plan.final_shape.corner_rounding + 1e-5,
        None => 1e-5,
    };
    if plan.status == Status::Planned && dev.max > allowed {
        r.violations.push(format!(
            "final shape: {:.4} mm from the input curve, more than the tolerance plus bend-radius rounding ({:.4} mm)",
            dev.max * 1e3,
            allowed * 1e3
        ));
    }
    r
}

fn check_motions(plan: &Plan, cell: &Cell, gripper: &HandE, states: &[WireState], r: &mut Report) {
    let Some(grasp) = &plan.grasp else {
        r.violations
            .push("the plan is marked planned but holds no grasp".into());
        return;
    };
    if plan.motions.len() != plan.sequence.len() + 1 {
        r.violations.push(format!(
            "{} motions for {} bends: expected an approach, one motion per later bend and a retreat",
            plan.motions.len(),
            plan.sequence.len()
        ));
        return;
    }
    let limits = &cell.arm.limits;
    let fine = RrtConfig {
        seed: 0,
        step: 0.0,
        resolution: CHECK_RESOLUTION,
        reach: 0.8,
        max_iterations: 0,
        time: Duration::ZERO,
        lower: limits.lower,
        upper: limits.upper,
    };
    let to_tcp = grasp.tcp_in_wire.inverse();
    let mut previous_end: Option<Joints> = None;
    for (m, motion) in plan.motions.iter().enumerate() {
        let label = format!("motion {} ({:?})", m + 1, motion.kind);
        if motion.q.is_empty() || motion.q.len() != motion.t.len() {
            r.violations.push(format!(
                "{label}: {} times for {} joint positions",
                motion.t.len(),
                motion.q.len()
            ));
            continue;
        }
        let expected_kind_ok = match (m, motion.kind) {
            (0, LegKind::Approach) => true,
            (m, LegKind::Retreat) => m == plan.motions.len() - 1,
            (m, LegKind::Pull | LegKind::PickAndPlace) => m > 0 && m < plan.motions.len() - 1,
            _ => false,
        };
        if !expected_kind_ok {
            r.violations.push(format!(
                "{label}: a {:?} cannot come at this point",
                motion.kind
            ));
            continue;
        }
        let done = m.min(plan.sequence.len());
        let Some(wire) = states.get(done) else {
            continue;
        };
        if let Some(prev) = previous_end
            && super::super::motion::joint_distance(&prev, &motion.q[0]) > 1e-9
        {
            r.violations.push(format!(
                "{label}: does not start where the previous motion ended"
            ));
        }
        previous_end = motion.q.last().copied();
        // Where the wire must be at the end (the next bend's placement) or start (the
        // retreat's).
        let (anchor_step, anchor_at_end) = if motion.kind == LegKind::Retreat {
            (plan.sequence.len() - 1, false)
        } else {
            (m, true)
        };
        let anchor = &plan.sequence[anchor_step].placement;
        let q_anchor = if anchor_at_end {
            motion.q.last().expect("not empty")
        } else {
            &motion.q[0]
        };
        let tcp = cell.tcp(q_anchor);
        let want = anchor.then(&grasp.tcp_in_wire);
        if tcp.pos.distance(want.pos) > 1e-6 {
            r.violations.push(format!(
                "{label}: the gripper is {:.4} mm from where the wire's placement puts the grasp",
                tcp.pos.distance(want.pos) * 1e3
            ));
        }
        // Speeds.
        for k in 1..motion.q.len() {
            let dt = motion.t[k] - motion.t[k - 1];
            if dt.is_nan() || dt <= 0.0 {
                r.violations
                    .push(format!("{label}: time does not increase at waypoint {k}"));
                break;
            }
            for i in 0..6 {
                let speed = (motion.q[k][i] - motion.q[k - 1][i]).abs() / dt;
                if speed > limits.velocity[i] * (1.0 + 1e-9) {
                    r.violations.push(format!(
                        "{label}: joint {} at {speed:.3} rad/s between waypoints {} and {k} (limit {:.3})",
                        i + 1,
                        k - 1,
                        limits.velocity[i]
                    ));
                }
            }
        }
        // Limits and collisions, densely.
        // The punch waits where it parked after the previous bend, and moves to where
        // the next starts from during the motion: both are obstacles throughout.
        let mut punches = Vec::new();
        if m > 0 {
            punches.push(plan.sequence[m - 1].punch_park);
        }
        if let Some(next) = plan.sequence.get(m) {
            punches.push(next.punch_park);
        }
        let cell_now = &cell.with_punches_at(&punches);
        let pass_line = (motion.kind == LegKind::Pull)
            .then(|| {
                let first = wire.segments.first()?;
                Some((
                    anchor.point(first.a),
                    anchor.rot * (first.b - first.a).normalize(),
                ))
            })
            .flatten();
        let mut reported = false;
        for w in 0..motion.q.len().saturating_sub(1) {
            let (a, b) = (motion.q[w], motion.q[w + 1]);
            let steps = edge_steps(&a, &b, &fine);
            for s in 0..=steps {
                let q = lerp(&a, &b, s as f64 / steps as f64);
                r.configurations_checked += 1;
                if !limits.contains(&q) {
                    r.violations.push(format!(
                        "{label}: outside the joint limits near waypoint {w}"
                    ));
                    reported = true;
                    break;
                }
                let held = HeldWire {
                    segments: &wire.segments,
                    radius: wire.diameter / 2.0,
                    to_tcp,
                    grip_s: grasp.s,
                    // Everywhere against the whole cell (rollers 0.5 mm thinner, as the
                    // wire rests on them); in a pull, not the stretch in the roller gap.
                    against_cell: true,
                    pass_line,
                };
                if let Some(c) = cell_now.collides(&q, gripper, Some(&held)) {
                    r.violations
                        .push(format!("{label}: collision near waypoint {w}: {c:?}"));
                    reported = true;
                    break;
                }
            }
            if reported {
                break;
            }
        }
        r.motions_checked += 1;
    }
}
