//! `wirebend plan`: curve → bend set → search with the simulator and the motion level
//! composed → the `Plan` document.

use super::TaskChecker;
use super::fitting::{FitAsk, Fitted, fit_ends, fit_holding};
use super::motion_level::{LegCache, MotionConfig, PlanChecker, PlanState, SegmentLegs};
use super::orders::{OrderSearch, SearchSettings, Searched, task_level};
use super::pick_and_places;
use crate::bend::{BendParams, BendSet, forward_chain};
use crate::geom::{MEASURE_CHORD, Vec3, deviation};
use crate::machine::Tooling;
use crate::motion::{CORNER, time_parameterise_smooth};
use crate::plan::format::document::*;
use crate::robot::CellFile;
use crate::search::{Answer, Checker, PrefixTrie, ProgressHook};
use crate::shape::Curve;
use crate::sim::Simulator;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::time::{Duration, Instant};

/// Which end of the curve the robot holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HoldChoice {
    Start,
    End,
    /// The start, or the end when holding the start gives no plan.
    Auto,
}

impl HoldChoice {
    /// The held ends tried, in order.
    fn ends(self) -> &'static [HeldEnd] {
        match self {
            HoldChoice::Start => &[HeldEnd::Start],
            HoldChoice::End => &[HeldEnd::End],
            HoldChoice::Auto => &[HeldEnd::Start, HeldEnd::End],
        }
    }
}

#[derive(Clone, Debug)]
pub struct Settings {
    /// The fit's tolerance (m): on the wire for the minimax fit, on the polyline for RDP.
    pub tolerance: f64,
    /// How the curve becomes bends.
    pub fit: crate::bend::FitOptions,
    pub grip_allowance: f64,
    /// Straight kept beyond the minimum flange at the free end (m).
    pub free_end_margin: f64,
    pub merge_short: bool,
    pub hold: HoldChoice,
    pub seed: u64,
    pub time_limit: Duration,
    /// The time limit the user gave, when `time_limit` is a share of it (each held end
    /// and fit tried gets one): reports name the user's own.
    pub stated_time_limit: Option<Duration>,
    /// Search for the fewest regrasps, then pick-and-places, then the shortest cycle (anytime, within the time limit)
    pub best: bool,
    pub motion_attempts: usize,
    /// Grasp positions' spacing along the grip allowance (m) and approach step (rad).
    pub grasp_spacing: f64,
    pub roll_step: f64,
    /// Make a bend's rotation by lifting the wire instead of twisting it wherever the
    /// lift needed is at most this (rad); `None`: always twist.
    pub max_lift: Option<f64>,
    /// Let the robot regrasp where no held grasp can make the next bend.
    pub regrasp: bool,
    /// Where the fit at the tolerance has no plan (a proof, not a time limit), fit again
    /// at [`REFINE_FACTOR`] of the tolerance, up to [`REFINE_LEVELS`] times: shorter straights and
    /// gentler bends keep a coil clear of the machine where long ones hit it.
    pub refine_fit: bool,
    /// Make every bend in this punch direction (calibration coupons); `None`: either.
    pub direction: Option<crate::sim::Direction>,
    /// How the robot program executes the motions.
    pub robot_motion: crate::plan::format::program::RobotMotion,
    /// Progress lines while the search runs (none by default).
    pub progress: Option<ProgressHook>,
    /// RRT-Connect iterations of a pick-and-place transit in the search's first pass;
    /// a second pass at the full budget runs only if the first finds no plan and some
    /// transit ran out of iterations.
    pub first_pass_transit_iterations: usize,
}

/// Every default of the planner, once, in the units people type (the command line's
/// flags take their defaults from here; `Settings::default()` converts them to SI).
pub mod defaults {
    pub const TOLERANCE_MM: f64 = 1.0;
    pub const WIRE_DIAMETER_MM: f64 = 1.6;
    pub const GRIP_ALLOWANCE_MM: f64 = 100.0;
    pub const FREE_END_MARGIN_MM: f64 = crate::machine::FREE_END_MARGIN * 1e3;
    /// The material every plan is compensated for unless told `--material none`
    /// (the galvanised steel entry for the wire's diameter).
    pub const MATERIAL: &str = crate::material::DEFAULT_MATERIAL;
    pub const SEED: u64 = 1;
    pub const TIME_LIMIT_S: f64 = 60.0;
    pub const MOTION_ATTEMPTS: usize = 8;
    pub const GRASP_SPACING_MM: f64 = 20.0;
    pub const ROLL_STEP_DEG: f64 = 15.0;
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            tolerance: defaults::TOLERANCE_MM * 1e-3,
            fit: Default::default(),
            grip_allowance: defaults::GRIP_ALLOWANCE_MM * 1e-3,
            free_end_margin: defaults::FREE_END_MARGIN_MM * 1e-3,
            merge_short: false,
            hold: HoldChoice::Auto,
            seed: defaults::SEED,
            time_limit: Duration::from_secs_f64(defaults::TIME_LIMIT_S),
            stated_time_limit: None,
            best: false,
            motion_attempts: defaults::MOTION_ATTEMPTS,
            grasp_spacing: defaults::GRASP_SPACING_MM * 1e-3,
            roll_step: defaults::ROLL_STEP_DEG.to_radians(),
            max_lift: None,
            regrasp: true,
            refine_fit: true,
            direction: None,
            robot_motion: Default::default(),
            progress: None,
            first_pass_transit_iterations: FIRST_PASS_TRANSIT_ITERATIONS,
        }
    }
}

impl Settings {
    /// Checks every number: the first bad setting and what it must be.
    pub fn validate(&self) -> std::result::Result<(), (Setting, &'static str)> {
        let checks = [
            (
                Setting::Tolerance,
                crate::bend::fit::tolerance::TOLERANCE_RANGE.contains(&self.tolerance),
                "the tolerance must be from 0.001 to 100 mm",
            ),
            (
                Setting::GripAllowance,
                self.grip_allowance.is_finite() && (0.0..=2.0).contains(&self.grip_allowance),
                "the grip allowance must be from 0 to 2000 mm",
            ),
            (
                Setting::FreeEndMargin,
                self.free_end_margin.is_finite() && (0.0..=0.1).contains(&self.free_end_margin),
                "the free-end margin must be between 0 and 100 mm",
            ),
            (
                Setting::GraspSpacing,
                self.grasp_spacing.is_finite() && self.grasp_spacing >= 1e-3,
                "the grasp spacing must be at least 1 mm",
            ),
            (
                Setting::RollStep,
                self.roll_step.is_finite()
                    && self.roll_step >= 1f64.to_radians()
                    && self.roll_step <= 2.0 * PI,
                "the grasp approach step must be between 1° and 360°",
            ),
            (
                Setting::MaxLift,
                self.max_lift
                    .is_none_or(|l| l.is_finite() && l > 0.0 && l < PI / 2.0),
                "the largest lift must be between 0° and 90°",
            ),
            (
                Setting::TimeLimit,
                !self.time_limit.is_zero(),
                "the time limit must be positive",
            ),
        ];
        match checks.into_iter().find(|(_, ok, _)| !ok) {
            Some((setting, _, why)) => Err((setting, why)),
            None => Ok(()),
        }
    }
}

/// A setting `Settings::validate` can refuse (the command line maps it to its flag).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Setting {
    Tolerance,
    GripAllowance,
    FreeEndMargin,
    GraspSpacing,
    RollStep,
    MaxLift,
    TimeLimit,
}

/// RRT-Connect iterations of a pick-and-place transit in the planner's first pass
/// (the full budget is [`default_rrt`]'s).
pub const FIRST_PASS_TRANSIT_ITERATIONS: usize = 400;

pub use super::home::HOME_RRT_ITERATIONS;

pub use super::motion_level::{default_rrt, planner_reach};
pub use crate::plan::format::derived::{
    DESIRED_POINTS, SHAPE_CHORD, corner_rounding, shape_measure, thin, world_points,
};

/// Plans `curve`, unverified (`crate::plan::plan` verifies what it returns). Errors are
/// problems with the input (the curve cannot be made into a bend set); "no plan exists"
/// is an answer, in the plan's status.
pub fn plan(
    curve: &Curve,
    tooling: &Tooling,
    cell_file: &CellFile,
    settings: &Settings,
    progress: &dyn Fn(&str),
) -> crate::Result<Plan> {
    let ends = settings.hold.ends();
    // The time limit covers every end and every fit tried.
    let deadline = Instant::now() + settings.time_limit;
    let mut first: Option<Plan> = None;
    // What each finer fit tried said, for the report of the plan returned.
    let mut tried: Vec<String> = Vec::new();
    let levels = REFINE_LEVELS * u32::from(settings.refine_fit);
    let mut fit_seconds = 0.0;
    let mut refinable = true;
    let mut fit_failure: Option<crate::Error> = None;
    // The line of `tried` that `fit_failure` is, which the report notes by itself.
    let mut failure_line: Option<String> = None;
    for level in 0..=levels {
        let tolerance = settings.tolerance * REFINE_FACTOR.powi(level as i32);
        let mut proofs = 0;
        let mut unfit = 0; // ends whose fit failed here: decided at once, like a proof
        let mut finer_limit: Option<Plan> = None;
        // The end whose search this fit's share ran out, for the time the others left.
        let mut limited: Option<HeldEnd> = None;
        // A finer fit takes at least as long as the coarser one did (about twice): one
        // that cannot finish in what is left is not started, so the command keeps its
        // time limit.
        let left = deadline.saturating_duration_since(Instant::now());
        if level > 0 && left.as_secs_f64() < fit_seconds * 2.0 {
            first
                .iter_mut()
                .for_each(|p| p.input.notes.push(untried_note(tolerance)));
            break;
        }
        let fits = fit_level(
            curve,
            tooling,
            &settings.share(left, tolerance),
            ends,
            progress,
        );
        for (k, (&end, fit)) in ends.iter().zip(fits).enumerate() {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() && first.is_some() {
                break;
            }
            // Each end gets its share of what is left: holding the start may never finish.
            let share = left / (ends.len() - k) as u32;
            progress(&holding_line(end, tolerance, share));
            let settings = settings.share(share, tolerance);
            let (corners_only, seconds) = fit
                .as_ref()
                .map_or((false, 0.0), |f| (f.corners_only, f.seconds));
            // Past the plan reported on, a fit's verdict is all that is needed of it.
            let brief = first.is_some();
            let answered =
                fit.and_then(|f| answer_fitted(f, brief, tooling, cell_file, &settings, progress));
            if answered.is_ok() {
                // Every bend a sharp corner of the input: a finer fit bends the same.
                refinable &= !corners_only;
                fit_seconds = fit_seconds.max(seconds);
            }
            // A fit that fails for one held end leaves the other end its chance.
            let mut p = match answered {
                Ok(Answered::Plan(p)) => *p,
                Ok(Answered::Refused(r)) => {
                    proofs += 1;
                    tried.push(refused_tried(tolerance, &r, end));
                    continue;
                }
                Err(e) => {
                    let line = format!("at {:.3} mm, holding its {end}: {e}", tolerance * 1e3);
                    failure_line.get_or_insert(line.clone());
                    tried.push(line);
                    fit_failure.get_or_insert(e);
                    unfit += 1;
                    continue;
                }
            };
            if p.status == Status::Planned {
                return Ok(planned(p, level, &tried, tolerance));
            }
            if p.status == Status::NoPlan {
                proofs += 1;
            }
            if p.status == Status::LimitReached {
                limited.get_or_insert(end);
            }
            tried.push(fit_tried(tolerance, &p, end));
            if level > 0 && p.status == Status::LimitReached && finer_limit.is_none() {
                // The coarser fits have no plan, and this one was not decided: unless
                // the other end plans, the answer is the time limit, about this fit.
                p.input.notes.push(finer_limit_note(&tried, tolerance, &p));
                finer_limit = Some(p);
                continue;
            }
            first.get_or_insert(p);
        }
        // The other ends were decided early (proved, or their fit failed): the undecided
        // one gets what they left.
        let left = deadline.saturating_duration_since(Instant::now());
        let retry = limited.filter(|_| {
            ends.len() > 1 && proofs + unfit + 1 == ends.len() && left >= RETRY_AT_LEAST
        });
        if let Some(end) = retry
            && let Some(p) = search_again(
                curve,
                tooling,
                cell_file,
                settings,
                (tolerance, end),
                left,
                progress,
            )
        {
            let retried = Retried {
                plan: p,
                end,
                level,
                tolerance,
            };
            let level_state = LevelState {
                proofs: &mut proofs,
                finer_limit: &mut finer_limit,
            };
            if let Some(p) = retried.settle(level_state, &mut tried, &mut first) {
                return Ok(planned(p, level, &tried, tolerance));
            }
        }
        if let Some(p) = finer_limit {
            return Ok(p);
        }
        // Refine only past proofs: a time limit reached says nothing of the finer fit,
        // and leaves it no time anyway.
        if proofs < ends.len() || !refinable {
            break;
        }
    }
    unplanned(first, fit_failure, &tried, failure_line.as_deref())
}

/// The report of a curve with no plan: the first fit's answer, with what every other
/// fit `tried` (the other held end, the finer fits; not `failure_line`, the fit that
/// failed as `fit_failure`, noted by itself) said in its notes.
fn unplanned(
    first: Option<Plan>,
    fit_failure: Option<crate::Error>,
    tried: &[String],
    failure_line: Option<&str>,
) -> crate::Result<Plan> {
    let Some(mut p) = first else {
        return Err(fit_failure.expect("an end is tried: it plans or its fit fails"));
    };
    // The report is the first fit's own.
    let own = fit_tried(p.input.tolerance.unwrap_or_default(), &p, p.input.held_end);
    let others: Vec<&str> = tried
        .iter()
        .map(String::as_str)
        .filter(|t| *t != own && Some(*t) != failure_line)
        .collect();
    if let Some(e) = &fit_failure {
        p.input
            .notes
            .push(format!("another held end or fit could not be fitted: {e}"));
    }
    if !others.is_empty() {
        p.input.notes.push(format!(
            "every other fit tried has no plan either: {}",
            others.join("; ")
        ));
    }
    Ok(p)
}

/// A second search of the end a fit's share left undecided.
struct Retried {
    plan: Plan,
    end: HeldEnd,
    level: u32,
    tolerance: f64,
}

/// What a fit level has decided so far: the held ends proved to have no plan, and the
/// undecided finer fit that is the answer unless another end plans.
struct LevelState<'a> {
    proofs: &'a mut usize,
    finer_limit: &'a mut Option<Plan>,
}

impl Retried {
    /// The plan to return when the second search planned; otherwise its verdict goes
    /// into the level's state, what was tried, and the first fit's plan.
    fn settle(
        self,
        level: LevelState,
        tried: &mut [String],
        first: &mut Option<Plan>,
    ) -> Option<Plan> {
        let Retried {
            plan: mut p,
            end,
            level: fit_level,
            tolerance,
        } = self;
        match p.status {
            Status::Planned => return Some(p),
            Status::NoPlan => {
                *level.proofs += 1;
                let said = fit_tried(tolerance, &p, end);
                let mine = format!("holding its {end}");
                if let Some(t) = tried.iter_mut().rev().find(|t| t.contains(&mine)) {
                    *t = said;
                }
                *level.finer_limit = None;
                if fit_level == 0 {
                    *first = Some(p);
                }
            }
            _ => match level.finer_limit.take() {
                Some(f) => {
                    p.input.notes = f.input.notes;
                    *level.finer_limit = Some(p);
                }
                None if fit_level == 0 => *first = Some(p),
                None => {}
            },
        }
        None
    }
}

/// How long past the time limit a failed search may spend finding the longest start of
/// the free-end-first order for its report.
const REPORT_SLACK: Duration = Duration::from_millis(500);

/// How many times a fit with no plan is refined, and by what the tolerance is multiplied
/// each time: six steps of 0.8 reach a quarter of it, and a fit that coils into the
/// machine at one tolerance is tried at the nearest ones that may not (the bundled 2-turn
/// helix: 13 bends at 1 mm have no order, 14 at 0.8 mm plan in about 2 s).
pub const REFINE_LEVELS: u32 = 6;
pub const REFINE_FACTOR: f64 = 0.8;

/// The least time worth a second search of a held end the first share left undecided.
const RETRY_AT_LEAST: Duration = Duration::from_secs(2);

pub use super::orders::BEST_FINALISTS;

impl Settings {
    /// The punch directions each bend may be made in.
    fn directions(&self) -> Vec<crate::sim::Direction> {
        match self.direction {
            Some(d) => vec![d],
            None => crate::sim::Direction::BOTH.to_vec(),
        }
    }

    /// These settings for one fit at `tolerance` and held end, with `time` of the limit:
    /// the limit the user gave is still the one stated.
    fn share(&self, time: Duration, tolerance: f64) -> Settings {
        Settings {
            time_limit: time,
            stated_time_limit: Some(self.stated_time_limit.unwrap_or(self.time_limit)),
            tolerance,
            ..self.clone()
        }
    }
}

/// The progress line of one held end's search.
fn holding_line(end: HeldEnd, tolerance: f64, share: Duration) -> String {
    format!(
        "holding the curve's {end} at a tolerance of {:.3} mm ({:.0} s of the time limit)",
        tolerance * 1e3,
        share.as_secs_f64()
    )
}

fn untried_note(tolerance: f64) -> String {
    format!(
        "a finer fit (at {:.3} mm) was not tried: too little of the time limit was left to fit it",
        tolerance * 1e3
    )
}

/// A plan found at refinement `level` (0: the fit asked), noted.
fn planned(mut p: Plan, level: u32, tried: &[String], tolerance: f64) -> Plan {
    if level > 0 {
        p.input.notes.push(finer_fit_note(tried, tolerance, &p));
    }
    p
}

/// The held end `end` of the fit at `tolerance` searched again with `left` of the time
/// limit; `None` when its fit fails.
fn search_again(
    curve: &Curve,
    tooling: &Tooling,
    cell_file: &CellFile,
    settings: &Settings,
    (tolerance, end): (f64, HeldEnd),
    left: Duration,
    progress: &dyn Fn(&str),
) -> Option<Plan> {
    progress(&format!(
        "holding the curve's {end} again at {:.3} mm, with the {:.0} s the other end left",
        tolerance * 1e3,
        left.as_secs_f64()
    ));
    let again = settings.share(left, tolerance);
    plan_holding(curve, tooling, cell_file, &again, end, progress)
        .ok()
        .map(|(p, _)| p)
}

/// What a fit the task level refused said, for the notes of the plan returned.
fn refused_tried(tolerance: f64, r: &Refused, end: HeldEnd) -> String {
    tried_line(tolerance, r.bends, end, Some((r.bend, &r.reason)))
}

/// What a fit that did not plan said, for the notes of the plan returned.
fn fit_tried(tolerance: f64, p: &Plan, end: HeldEnd) -> String {
    let blocked = p.blocked.as_ref().map(|b| (b.bend, b.reason.as_str()));
    tried_line(tolerance, p.bend_set.bends.len(), end, blocked)
}

/// One fit's line in the notes: its tolerance, bends, held end and the bend blocked.
fn tried_line(
    tolerance: f64,
    bends: usize,
    end: HeldEnd,
    blocked: Option<(usize, &str)>,
) -> String {
    let why = blocked.map_or_else(
        || "no plan".to_string(),
        |(bend, reason)| format!("bend {} is blocked — {}", bend + 1, first_clause(reason)),
    );
    format!(
        "at {:.3} mm, {bends} bends, holding its {end}: {why}",
        tolerance * 1e3
    )
}

/// The note of an undecided finer fit: the coarser fits' proofs, `tried` but its own.
fn finer_limit_note(tried: &[String], tolerance: f64, p: &Plan) -> String {
    format!(
        "a finer fit than asked, because the coarser ones cannot be bent: {}; the fit at {:.3} mm ({} bends) was still being searched at the time limit",
        tried[..tried.len() - 1].join("; "),
        tolerance * 1e3,
        p.bend_set.bends.len()
    )
}

fn finer_fit_note(tried: &[String], tolerance: f64, p: &Plan) -> String {
    format!(
        "a finer fit than asked, because the coarser ones cannot be bent: {}; this plan bends the fit at {:.3} mm ({} bends), which is within the tolerance asked too",
        tried.join("; "),
        tolerance * 1e3,
        p.bend_set.bends.len()
    )
}

/// A blocked report's reason up to its first explanation, for a one-line summary.
fn first_clause(reason: &str) -> &str {
    reason.split(';').next().unwrap_or(reason).trim()
}

/// Fits and plans the curve holding `end`; also says whether every bend is one of the
/// input's sharp corners (a finer fit would make the same bends).
fn plan_holding(
    curve: &Curve,
    tooling: &Tooling,
    cell_file: &CellFile,
    settings: &Settings,
    end: HeldEnd,
    progress: &dyn Fn(&str),
) -> crate::Result<(Plan, bool)> {
    progress(&format!(
        "simplifying and building the bend set (holding the {end} end)"
    ));
    let fitted = fit_holding(&fit_ask(curve, tooling, settings), end)?;
    let corners_only = fitted.corners_only;
    // The fit's time counts against the limit: the whole command keeps its promise.
    let settings = Settings {
        time_limit: settings
            .time_limit
            .saturating_sub(Duration::from_secs_f64(fitted.seconds)),
        ..settings.clone()
    };
    let plan = plan_fitted(fitted, tooling, cell_file, &settings, progress)?;
    Ok((plan, corners_only))
}

/// Every end's fit at `settings.tolerance`, side by side.
fn fit_level(
    curve: &Curve,
    tooling: &Tooling,
    settings: &Settings,
    ends: &[HeldEnd],
    progress: &dyn Fn(&str),
) -> Vec<crate::Result<Fitted>> {
    for end in ends {
        progress(&format!(
            "simplifying and building the bend set (holding the {end} end) at {:.3} mm",
            settings.tolerance * 1e3
        ));
    }
    fit_ends(&fit_ask(curve, tooling, settings), ends)
}

/// What the fit of `curve` is asked under `settings`.
fn fit_ask<'a>(curve: &'a Curve, tooling: &'a Tooling, settings: &'a Settings) -> FitAsk<'a> {
    FitAsk {
        curve,
        tooling,
        params: BendParams {
            free_end_margin: settings.free_end_margin,
            ..tooling.bend_params(settings.grip_allowance, settings.merge_short)
        },
        tolerance: settings.tolerance,
        fit: &settings.fit,
        max_lift: settings.max_lift,
    }
}

/// Plans a fitted bend set, with the fit's time in its phases.
fn plan_fitted(
    fitted: Fitted,
    tooling: &Tooling,
    cell_file: &CellFile,
    settings: &Settings,
    progress: &dyn Fn(&str),
) -> crate::Result<Plan> {
    let mut plan = plan_bend_set(
        &fitted.set,
        fitted.input,
        tooling,
        cell_file,
        settings,
        progress,
    )?;
    plan.stats
        .phase_seconds
        .insert("bend set".into(), fitted.seconds);
    Ok(plan)
}

/// A fitted bend set's answer. `brief` where only its verdict matters (a fit the
/// ladder tries after the plan it reports on): the task level's proof that no order
/// makes it is told at once; otherwise, or without a proof, the full search's plan.
fn answer_fitted(
    fitted: Fitted,
    brief: bool,
    tooling: &Tooling,
    cell_file: &CellFile,
    settings: &Settings,
    progress: &dyn Fn(&str),
) -> crate::Result<Answered> {
    if brief && let Some(refused) = task_refusal(&fitted.set, tooling, settings) {
        return Ok(Answered::Refused(refused));
    }
    plan_fitted(fitted, tooling, cell_file, settings, progress).map(|p| Answered::Plan(Box::new(p)))
}

/// A bend set's answer: its plan, or the task level's proof that it has none.
enum Answered {
    Plan(Box<Plan>),
    Refused(Refused),
}

/// The task level's proof that no order makes a bend set: its bend count, and the bend
/// the free-end-first start is blocked at, with why.
struct Refused {
    bends: usize,
    bend: usize,
    reason: String,
}

/// The task level's proof from the end that no order of `set` exists, when it finds
/// one; `None` otherwise (an order may exist, or the proof ran out of its time).
fn task_refusal(set: &BendSet, tooling: &Tooling, settings: &Settings) -> Option<Refused> {
    if tooling.accepts(set).is_err() || set.bends.is_empty() {
        return None;
    }
    let sim = Simulator::new(tooling.clone());
    let directions = settings.directions();
    // The proof from the end, within the share the task level gives it.
    let deadline = Instant::now() + settings.time_limit / 10;
    let proof = super::last_bend::prove_no_order(&sim, set, &directions, deadline)?;
    let examples = proof.examples;
    let mut checker = TaskChecker::new(&sim, set);
    checker.directions = directions;
    let (_, bend, reason) = longest_start(&checker, Instant::now() + REPORT_SLACK);
    let reason = reason
        .or_else(|| examples.get(bend).cloned().flatten())
        .map(|r| r.to_string())
        .unwrap_or_else(|| "no order makes every bend".into());
    Some(Refused {
        bends: set.bends.len(),
        bend,
        reason,
    })
}

/// Plans a bend set directly; `input` describes the curve it came from.
///
/// With `--best` the default search runs first, so the best plan is never worse than
/// the first one it would have found; what is left of the time limit then goes to the
/// ranked search (fewest regrasps, then pick-and-places, then the shortest cycle), and
/// the better of the two is kept: at the limit the best found so far is the answer,
/// not a time limit reached.
pub fn plan_bend_set(
    set: &BendSet,
    input: Input,
    tooling: &Tooling,
    cell_file: &CellFile,
    settings: &Settings,
    progress: &dyn Fn(&str),
) -> crate::Result<Plan> {
    if !settings.best {
        return plan_bend_set_once(set, input, tooling, cell_file, settings, progress);
    }
    let started = Instant::now();
    let once = |input: Input, settings: &Settings| {
        plan_bend_set_once(set, input, tooling, cell_file, settings, progress)
    };
    let first = once(
        input.clone(),
        &Settings {
            best: false,
            ..settings.clone()
        },
    )?;
    if first.status != Status::Planned {
        return Ok(first);
    }
    let left = settings.time_limit.saturating_sub(started.elapsed());
    if left < Duration::from_secs(1) {
        return Ok(noted(
            first,
            "--best: no time was left to rank orders after the first plan",
        ));
    }
    let ranked = once(
        input,
        &Settings {
            time_limit: left,
            stated_time_limit: Some(settings.stated_time_limit.unwrap_or(settings.time_limit)),
            ..settings.clone()
        },
    )?;
    let seconds = started.elapsed().as_secs_f64();
    let (best, was) = (ranked.stats.cycle_time, first.stats.cycle_time);
    let bound = tooling.machine_seconds_at_least(set);
    let gap = |cycle: f64| {
        format!(
            "not proved optimal: no order takes less than {bound:.1} s (the punch winding each bend and back, at its speed), {:.1} s below this plan's cycle",
            cycle - bound
        )
    };
    // The ranked search's own order: fewer regrasps, then fewer pick-and-places, then
    // the shorter cycle.
    let key = |p: &Plan| (p.grasps.len(), p.stats.pick_and_places, p.stats.cycle_time);
    let better = key(&ranked).partial_cmp(&key(&first)) == Some(std::cmp::Ordering::Less);
    let handling = |p: &Plan| (p.grasps.len().saturating_sub(1), p.stats.pick_and_places);
    Ok(match ranked.status {
        Status::Planned if better && handling(&ranked) == handling(&first) => noted(
            ranked,
            &format!(
                "--best: the shortest cycle found in {seconds:.0} s ({best:.1} s; the first plan found takes {was:.1} s); {}",
                gap(best)
            ),
        ),
        Status::Planned if better => {
            let ((r, p), (r0, p0)) = (handling(&ranked), handling(&first));
            noted(
                ranked,
                &format!(
                    "--best: ranked by fewer regrasps, then fewer pick-and-places, then the cycle: {r} regrasps and {p} pick-and-places, found in {seconds:.0} s (the first plan found: {r0} and {p0}), with a cycle of {best:.1} s (the first plan's {was:.1} s); {}",
                    gap(best)
                ),
            )
        }
        _ => noted(
            first,
            &format!(
                "--best: no order with fewer regrasps or a shorter cycle was found in {seconds:.0} s; this is the first plan found; {}",
                gap(was)
            ),
        ),
    })
}

fn noted(mut plan: Plan, note: &str) -> Plan {
    plan.input.notes.push(note.to_string());
    plan
}

fn plan_bend_set_once(
    set: &BendSet,
    input: Input,
    tooling: &Tooling,
    cell_file: &CellFile,
    settings: &Settings,
    progress: &dyn Fn(&str),
) -> crate::Result<Plan> {
    tooling.accepts(set)?;
    if set.bends.is_empty() {
        return Err(crate::Error::Invalid(
            "the wire has no bends: the curve is straight within the tolerance, so there is nothing for the machine to do".into(),
        ));
    }
    let set = set.clone();
    let d = set.wire_diameter;
    let machine = &tooling.machine;
    let mut phases = BTreeMap::new();
    let t = Instant::now();
    // The time limit counts from here: ranking grasps spends it too.
    let deadline = t + settings.time_limit;
    // A ranked search leaves a quarter of its time to plan its finalists' transits.
    let search_deadline = if settings.best {
        t + settings.time_limit.mul_f64(0.75)
    } else {
        deadline
    };
    let sim = Simulator::new(tooling.clone());
    let cell = cell_file.build(machine);
    let gripper = cell.gripper.closed_on(d);
    let config = MotionConfig {
        rrt: default_rrt(&cell, settings.seed),
        motion_attempts: settings.motion_attempts.max(1),
        regrasp: settings.regrasp,
        deadline: Some(deadline),
        grasp_spacing: settings.grasp_spacing,
        roll_step: settings.roll_step,
        directions: settings.directions(),
    };
    progress("ranking grasps");
    // The planner owns the motion level's memo: the re-search after a failed transit
    // depends on the failure staying recorded.
    let cache = LegCache::default();
    let checker = PlanChecker::new(&sim, &set, &cell, &gripper, config, &cache);
    phases.insert("grasps".into(), t.elapsed().as_secs_f64());

    let t = Instant::now();
    progress(&format!(
        "searching bend orders ({} bends, {} grasp tracks)",
        set.bends.len(),
        checker.track_count()
    ));
    let mut trie = PrefixTrie::default();
    // The task level first: it is the motion level's relaxation, about fifty times
    // cheaper a prefix, so its "no order" is the plan's too (and says the same as
    // `search`), and every prefix it rules out and every set of bends it proves a dead
    // end prunes the motion level's search.
    let task_phase = Instant::now();
    let search_settings = SearchSettings {
        best: settings.best,
        seed: settings.seed,
        time_limit: settings.time_limit,
        first_pass_transit_iterations: settings.first_pass_transit_iterations,
        progress: settings.progress.clone(),
    };
    let task = task_level(
        &sim,
        &set,
        &checker.config.directions,
        &search_settings,
        &mut trie,
    );
    phases.insert("task level".into(), task_phase.elapsed().as_secs_f64());
    let search = OrderSearch {
        checker: &checker,
        cache: &cache,
        cell_file,
        tooling,
        settings: &search_settings,
        progress_line: progress,
        search_deadline,
        deadline,
    };
    let searched = search.run(task, trie)?;
    if let Some(at) = searched.second_pass_from {
        phases.insert(
            "search, first pass".into(),
            at.duration_since(t).as_secs_f64(),
        );
    }
    let stats = searched.stats.clone();
    phases.insert("search".into(), t.elapsed().as_secs_f64());

    let t = Instant::now();
    progress("assembling the plan");
    let (status, state, legs, blocked) = outcome(searched, &checker, deadline, settings);
    let mut plan = assemble(
        &checker, &state, legs, tooling, cell_file, &set, input, status, blocked,
    );
    phases.insert("assembly".into(), t.elapsed().as_secs_f64());
    finish(&mut plan, &checker, tooling, settings, &mut phases);
    plan.stats.prefixes = stats.nodes;
    plan.stats.checks = stats.checks;
    plan.stats.trie_prunes = stats.trie_prunes;
    plan.stats.phase_seconds = phases;
    Ok(plan)
}

/// The search's answer as the plan's status, the state it reached (the longest start
/// for a failure), the transits of a found order and, for a failure, what blocked it.
fn outcome(
    searched: Searched,
    checker: &PlanChecker,
    deadline: Instant,
    settings: &Settings,
) -> (
    Status,
    PlanState,
    Option<SegmentLegs>,
    Option<BlockedReport>,
) {
    let Searched {
        answer,
        mut completed,
        stats,
        counts,
        ..
    } = searched;
    let set = checker.set;
    match &answer {
        Answer::Found { .. } => {
            let (state, legs) = completed.take().expect("a found order has its transits");
            (Status::Planned, state, Some(legs), None)
        }
        Answer::NoOrder { blocked, examples } => {
            let (state, bend, reason) = longest_start(checker, deadline + REPORT_SLACK);
            let counts = blocked
                .iter()
                .map(|m| m.iter().map(|(k, v)| ((*k).to_string(), *v)).collect())
                .collect();
            let reason = reason
                .or_else(|| examples.get(bend).cloned().flatten())
                .map(|r| r.to_string())
                .unwrap_or_else(|| "no order makes every bend".into());
            (
                Status::NoPlan,
                state,
                None,
                Some(BlockedReport {
                    bend,
                    reason,
                    counts,
                }),
            )
        }
        Answer::LimitReached => {
            let (state, bend, reason) = longest_start(checker, deadline + REPORT_SLACK);
            (
                Status::LimitReached,
                state,
                None,
                Some(BlockedReport {
                    bend,
                    reason: format!(
                        "the search stopped at the time limit{} before deciding; its deepest prefix made {} of {} bends; the longest start found is blocked at bend {} by: {}",
                        match settings.stated_time_limit {
                            Some(given) => format!(" ({:.0} s given)", given.as_secs_f64()),
                            None => format!(" ({:.0} s)", settings.time_limit.as_secs_f64()),
                        },
                        stats.deepest,
                        set.bends.len(),
                        bend + 1,
                        reason.map(|r| r.to_string()).unwrap_or_default()
                    ),
                    counts: counts.clone(),
                }),
            )
        }
    }
}

/// The finished plan's envelope, home moves and cycle: the cycle the chosen robot
/// program runs.
fn finish(
    plan: &mut Plan,
    checker: &PlanChecker,
    tooling: &Tooling,
    settings: &Settings,
    phases: &mut BTreeMap<String, f64>,
) {
    let t = Instant::now();
    if let (Some(m), Some(_)) = (&tooling.material, plan.final_shape.vs_bend_set) {
        plan.final_shape.envelope = Some(super::envelope::envelope(
            &plan.bend_set,
            m.angle_sigma_deg,
            settings.seed,
        ));
    }
    phases.insert("envelope".into(), t.elapsed().as_secs_f64());
    let t = Instant::now();
    plan.robot_motion = settings.robot_motion;
    if plan.status == Status::Planned {
        match super::home::plan_home(
            plan,
            checker.cell,
            &super::home::home_rrt(checker.cell, settings.seed),
        ) {
            Ok(home) => {
                plan.stats.cycle_time += home.out.t.last().copied().unwrap_or(0.0)
                    + home.back.t.last().copied().unwrap_or(0.0);
                plan.home = Some(home);
            }
            Err(why) => {
                plan.status = Status::NoPlan;
                plan.blocked = Some(BlockedReport {
                    bend: plan.sequence.last().map_or(0, |s| s.bend),
                    reason: format!(
                        "the bends can be made, but {why} (set home_deg in the cell file)"
                    ),
                    counts: Vec::new(),
                });
            }
        }
    }
    // The cycle the chosen robot program runs: its moves as that mode executes them
    // (movej stops at every waypoint), from home and back, and the machine's steps.
    if let Some(program) = crate::plan::format::program::plan_program(plan) {
        let machine: f64 = plan.sequence.iter().map(|s| s.duration).sum();
        plan.stats.cycle_time = program.arm_seconds + machine;
    }
    phases.insert("home moves".into(), t.elapsed().as_secs_f64());
}

/// Where path waypoint `i` landed in the timed waypoints (repeated points are dropped
/// by the timing).
fn waypoint_index(path: &[crate::robot::Joints], timed: &[[f64; 6]], i: usize) -> usize {
    let q = path[i.min(path.len() - 1)];
    timed.iter().position(|t| *t == q).unwrap_or(0)
}

/// Greedy: from the straight wire, keep making the first feasible bend in free-end-first
/// order. The state reached, the first bend it cannot make next, and why.
fn longest_start<C: Checker>(
    checker: &C,
    deadline: Instant,
) -> (C::State, usize, Option<C::Reason>) {
    let n = checker.bend_count();
    let mut state = checker.initial();
    let mut done = vec![false; n];
    loop {
        // Past the command's time limit the start found so far is the report's.
        if Instant::now() >= deadline {
            let next = (0..n).rev().find(|&b| !done[b]).unwrap_or(0);
            return (state, next, None);
        }
        let mut first_failure: Option<(usize, C::Reason)> = None;
        let mut advanced = false;
        for b in (0..n).rev().filter(|&b| !done[b]) {
            match checker.check(&state, b) {
                Ok((next, _)) => {
                    state = next;
                    done[b] = true;
                    advanced = true;
                    break;
                }
                Err(r) => {
                    first_failure.get_or_insert((b, r));
                }
            }
        }
        if !advanced {
            let (b, r) = first_failure
                .map(|(b, r)| (b, Some(r)))
                .unwrap_or((0, None));
            return (state, b, r);
        }
    }
}

/// The bend set as the plan makes it: when the material's two directions spring back
/// differently, each bend made carries the commanded angle of the direction it is made
/// in (the set was laid out with their mean before the directions were chosen), so its
/// released arcs, its table and its shape are the part the cell makes.
fn as_made(set: &BendSet, state: &PlanState, tooling: &Tooling) -> BendSet {
    let mut out = set.clone();
    if tooling.springback.symmetric() {
        return out;
    }
    for p in &state.steps {
        if let Some(b) = out.bends.get_mut(p.bend) {
            b.commanded = p.machine.commanded;
        }
    }
    out
}

/// The robot's motions of `legs`, timed, and the grasps they hold.
fn plan_motions(
    checker: &PlanChecker,
    state: &PlanState,
    set: &BendSet,
    legs: Option<SegmentLegs>,
) -> (Vec<Motion>, Vec<GraspRecord>) {
    let limits = checker.cell.arm.limits();
    let mut motions = Vec::new();
    let mut grasps = Vec::new();
    for (k, (track, legs)) in legs.iter().flatten().enumerate() {
        let g = checker.grasps[track.grasp];
        let from_step = state.segments[k].start;
        let wire = if from_step == 0 {
            crate::wire::WireState::straight(set)
        } else {
            state.steps[from_step - 1].after.as_ref().clone()
        };
        grasps.push(GraspRecord {
            index: track.grasp,
            s: g.s,
            roll: g.roll,
            flipped: g.flipped,
            branch: track.branch,
            from_step,
            tcp_in_wire: g.tcp_in_wire(&wire),
        });
        // Legs into this segment's placements in order; a later segment's regrasp first.
        let mut into = from_step;
        for leg in legs {
            // One sample per waypoint: each segment is a rest-to-rest trapezoid.
            let traj = time_parameterise_smooth(&leg.path, limits, CORNER);
            let punch_ready_at = match leg.kind {
                LegKind::Approach => Some(0),
                LegKind::Pull => Some(traj.q.len() - 1),
                LegKind::PickAndPlace => {
                    leg.lift_top.map(|i| waypoint_index(&leg.path, &traj.q, i))
                }
                LegKind::Retreat | LegKind::Regrasp => None,
            };
            let (bends_done, into_step) = match leg.kind {
                LegKind::Regrasp => (from_step, None),
                LegKind::Retreat => (state.steps.len(), None),
                _ => {
                    into += 1;
                    (into - 1, Some(into - 1))
                }
            };
            motions.push(Motion {
                kind: leg.kind,
                grasp: k,
                punch_ready_at,
                bends_done,
                into_step,
                t: traj.t,
                q: traj.q,
            });
        }
    }
    (motions, grasps)
}

/// The machine's steps of `state` as the plan records them, the wire in the world.
fn plan_steps(state: &PlanState, set: &BendSet, tooling: &Tooling) -> Vec<PlanStep> {
    let mut sequence = Vec::new();
    for p in &state.steps {
        let park = p.machine.park_angle();
        sequence.push(PlanStep {
            bend: p.bend,
            choice: if set.bends[p.bend].lift != 0.0 {
                Rotation::Lift
            } else {
                Rotation::Twist
            },
            direction: p.direction,
            commanded_angle: p.machine.commanded,
            expected_angle: set.bends[p.bend].angle,
            placement: p.placement,
            wire_before: world_points(&p.before.segments, &p.placement),
            wire_after: world_points(&p.after.segments, &p.placement),
            plate_angle: p.machine.plate_angle,
            punch_start: p.machine.punch_start,
            punch_end: p.machine.punch_end,
            punch_park: park,
            motor_start_steps: p.machine.motor_start_steps,
            motor_end_steps: p.machine.motor_end_steps,
            // The punch reaches `park` (where this bend starts from) while the robot moves.
            duration: p.machine.seconds(tooling),
        });
    }
    sequence
}

#[allow(clippy::too_many_arguments)]
fn assemble(
    checker: &PlanChecker,
    state: &PlanState,
    legs: Option<SegmentLegs>,
    tooling: &Tooling,
    cell_file: &CellFile,
    set: &BendSet,
    input: Input,
    status: Status,
    blocked: Option<BlockedReport>,
) -> Plan {
    let as_made = as_made(set, state, tooling);
    let set = &as_made;
    let sequence = plan_steps(state, set, tooling);
    let (motions, grasps) = plan_motions(checker, state, set, legs);
    let final_wire = state
        .wire()
        .cloned()
        .unwrap_or_else(|| crate::wire::WireState::straight(set));
    let shape: Vec<Vec3> = final_wire.chain.sample_points(MEASURE_CHORD);
    let desired: Vec<Vec3> = input.desired.iter().map(vec3).collect();
    let dev = deviation(&desired, &shape);
    let exact = forward_chain(set).sample_points(1e-6);
    let vs_set = (state.steps.len() == set.bends.len()).then(|| deviation(&shape, &exact).max);
    let corner = corner_rounding(set);
    let measure = input.tolerance.map(|tolerance| {
        shape_measure(
            &desired,
            tolerance,
            tooling,
            set,
            &final_wire.chain,
            input.merge_short,
            input.tight_turns,
        )
    });
    let pulls = motions.iter().filter(|m| m.kind == LegKind::Pull).count();
    let cycle: f64 = motions
        .iter()
        .map(|m| m.t.last().copied().unwrap_or(0.0))
        .sum::<f64>()
        + sequence.iter().map(|s| s.duration).sum::<f64>();
    let order: Vec<usize> = sequence.iter().map(|s| s.bend).collect();
    let picks = motions
        .iter()
        .filter(|m| m.kind == LegKind::PickAndPlace)
        .count();
    Plan {
        format: PLAN_FORMAT,
        generator: format!("wirebend {}", env!("CARGO_PKG_VERSION")),
        id: None,
        status,
        input,
        machine: tooling.machine.clone(),
        material: tooling.material.clone(),
        cell: cell_file.clone(),
        bend_set: set.clone(),
        sequence,
        grasps,
        motions,
        final_shape: FinalShape {
            points: final_wire
                .chain
                .sample_points(SHAPE_CHORD)
                .into_iter()
                .map(arr)
                .collect(),
            deviation_max: dev.max,
            deviation_mean: dev.mean,
            corner_rounding: corner,
            vs_bend_set: vs_set,
            measure,
            envelope: None,
        },
        blocked,
        home: None,
        robot_motion: Default::default(),
        hooks: None,
        stats: PlanStats {
            prefixes: 0,
            checks: 0,
            trie_prunes: 0,
            pulls,
            pick_and_places: picks,
            order_pick_and_places: pick_and_places(&order),
            cycle_time: cycle,
            phase_seconds: BTreeMap::new(),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_planners_edges_weigh_a_wrist_turn_by_its_reach() {
        let cell = CellFile::default().build(&crate::machine::Machine::default());
        let w = planner_reach(&cell);
        assert_eq!(w[0], 0.8);
        assert!(w.windows(2).all(|p| p[1] <= p[0]), "{w:?}");
        // A UR3e's last joint turns the flange, the hand and the wire: about half the
        // base's reach with 0.3 m of wire.
        assert!(w[5] > 0.35 && w[5] < 0.55, "{w:?}");
        let rrt = default_rrt(&cell, 1);
        let turn = |j: usize| {
            let mut b = [0.0; 6];
            b[j] = 1.0;
            crate::motion::edge_steps(&[0.0; 6], &b, &rrt)
        };
        assert_eq!(turn(0), 400, "a radian of the base: every 2 mm at 0.8 m");
        assert!(turn(5) < 280, "{}", turn(5));
    }

    #[test]
    fn a_brief_answer_refuses_only_what_the_full_search_refuses() {
        // The bundled two-turn helix: its fits at 1 and 0.8 mm have no order, the one at
        // 0.64 mm plans. The brief answer refuses the first two at once, as the full
        // search does, and plans the third.
        let curve =
            crate::shape::read_curve(std::path::Path::new("examples/helix.xyz"), None).unwrap();
        // The planner's own defaults, as `wirebend plan` runs it.
        let material = crate::material::Material::named(crate::material::DEFAULT_MATERIAL);
        let machine = crate::machine::Machine::default();
        let tooling = Tooling::with_material(machine, material, 1.6e-3).unwrap();
        let cell = CellFile::default();
        let ladder = [
            (0, HeldEnd::Start, true),
            (1, HeldEnd::End, true),
            (2, HeldEnd::Start, false),
        ];
        for (level, end, refused) in ladder {
            let tolerance = 1e-3 * REFINE_FACTOR.powi(level);
            let settings = Settings {
                tolerance,
                ..Settings::default()
            };
            let fitted = || fit_holding(&fit_ask(&curve, &tooling, &settings), end).unwrap();
            let full = plan_fitted(fitted(), &tooling, &cell, &settings, &|_| {}).unwrap();
            let brief = answer_fitted(fitted(), true, &tooling, &cell, &settings, &|_| {}).unwrap();
            match brief {
                Answered::Refused(r) => {
                    assert!(refused, "at {tolerance}: refused {}", r.reason);
                    assert_eq!(full.status, Status::NoPlan);
                    assert_eq!(r.bends, full.bend_set.bends.len());
                    assert!(r.bend < r.bends && !r.reason.is_empty());
                }
                Answered::Plan(p) => {
                    assert!(!refused, "at {tolerance}: {:?}", p.status);
                    assert_eq!((p.status, full.status), (Status::Planned, Status::Planned));
                }
            }
        }
    }

    #[test]
    fn validation_names_the_setting() {
        assert_eq!(Settings::default().validate(), Ok(()));
        let bad = |s: Settings| s.validate().unwrap_err().0;
        let d = Settings::default;
        assert_eq!(
            bad(Settings {
                tolerance: 0.0,
                ..d()
            }),
            Setting::Tolerance
        );
        assert_eq!(
            bad(Settings {
                grip_allowance: -1.0,
                ..d()
            }),
            Setting::GripAllowance
        );
        assert_eq!(
            bad(Settings {
                grasp_spacing: 1e-4,
                ..d()
            }),
            Setting::GraspSpacing
        );
        assert_eq!(
            bad(Settings {
                roll_step: 0.001,
                ..d()
            }),
            Setting::RollStep
        );
        assert_eq!(
            bad(Settings {
                max_lift: Some(2.0),
                ..d()
            }),
            Setting::MaxLift
        );
        assert_eq!(
            bad(Settings {
                time_limit: Duration::ZERO,
                ..d()
            }),
            Setting::TimeLimit
        );
    }
}
