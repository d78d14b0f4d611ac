use super::common::{CurveArgs, print_curve};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};
use wirebend::export::{ScriptHooks, bends_csv, machine_program, plan_json, urscript, viewer_html};
use wirebend::plan::document::{Plan, Status};
use wirebend::plan::motion_level::LegKind;
use wirebend::plan::planner::{HoldChoice, Setting, Settings, defaults, plan};
use wirebend::plan::program::RobotMotion;
use wirebend::robot::CellFile;
use wirebend::search::{Progress, ProgressHook};

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub curve: CurveArgs,
    #[command(flatten)]
    pub options: PlanOptions,
}

#[derive(clap::Args, Clone)]
pub struct PlanOptions {
    /// Cell description (TOML); defaults to the compiled-in cell.
    #[arg(long)]
    pub cell: Option<PathBuf>,
    /// Gripper and machine hooks of the robot program (TOML, docs/machine-protocol.md).
    #[arg(long)]
    pub hooks: Option<PathBuf>,
    /// Which end of the curve the robot holds.
    #[arg(long, value_enum, default_value = "auto")]
    pub hold: Hold,
    /// Seed of every random choice (RRT-Connect).
    #[arg(long, default_value_t = defaults::SEED)]
    pub seed: u64,
    /// Wall-time limit of the search (s).
    #[arg(long, default_value_t = defaults::TIME_LIMIT_S)]
    pub time_limit: f64,
    /// Search for the fewest regrasps, then pick-and-places, then the shortest cycle (anytime, within the time limit)
    #[arg(long)]
    pub best: bool,
    /// Grasps tried with motion planning per prefix before it counts as blocked.
    #[arg(long, default_value_t = defaults::MOTION_ATTEMPTS)]
    pub motion_attempts: usize,
    /// Spacing of the grasp positions along the grip allowance (mm).
    #[arg(long, default_value_t = defaults::GRASP_SPACING_MM)]
    pub grasp_spacing: f64,
    /// Step of the grasp approach directions about the wire (deg).
    #[arg(long, default_value_t = defaults::ROLL_STEP_DEG)]
    pub roll_step: f64,
    /// Make rotations by lifting the wire instead of twisting it where the lift needed
    /// is at most this (deg); default: always twist.
    #[arg(long, value_name = "DEG")]
    pub max_lift: Option<f64>,
    /// Hold one grasp throughout (the paper's common grasp): never regrasp.
    #[arg(long)]
    pub no_regrasp: bool,
    /// Plan the fit at the tolerance only. By default, when that fit can be shown to
    /// have no plan (not a time limit), the curve is fitted again at half the tolerance,
    /// up to twice, and the plan's notes say so.
    #[arg(long)]
    pub no_refine: bool,
    /// How robot.script moves the arm: `movel` (one movel per straight stretch, movej
    /// elsewhere; the verified path at the fewest lines), `movej` (joint moves only) or
    /// `servoj` (the timed trajectory streamed at 125 Hz). `check` verifies what the mode
    /// executes; docs/robot-program.md.
    #[arg(long, value_enum, default_value = "movel")]
    pub robot_motion: MotionMode,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Also print the search's statistics, planning times, grasp details and the
    /// simulator's fidelity.
    #[arg(long)]
    pub verbose: bool,
    /// Output directory.
    #[arg(short, long, default_value = "out")]
    pub output: PathBuf,
}

impl From<MotionMode> for RobotMotion {
    fn from(m: MotionMode) -> RobotMotion {
        match m {
            MotionMode::Movel => RobotMotion::Movel,
            MotionMode::Movej => RobotMotion::Movej,
            MotionMode::Servoj => RobotMotion::Servoj,
        }
    }
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum MotionMode {
    Movel,
    Movej,
    Servoj,
}

#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum Hold {
    Start,
    End,
    Auto,
}

/// The input line nearest bend `i`'s middle, as the bend set lays it out (in the
/// curve's coordinates): where on the user's drawing a bend is.
fn bend_line(plan: &Plan, curve: &wirebend::shape::Curve, i: usize) -> Option<usize> {
    let set = &plan.bend_set;
    let bend = set.bends.get(i)?;
    let mid = wirebend::bend::forward_chain(set).point_at(bend.s + 0.5 * set.arc_length(i));
    curve
        .points
        .iter()
        .zip(&curve.lines)
        .min_by(|a, b| a.0.distance(mid).total_cmp(&b.0.distance(mid)))
        .map(|(_, &line)| line)
}

/// What the plan took by default rather than from the user, in one line: each of these
/// changes the part or the cell it is for.
fn defaults_line(
    curve_args: &CurveArgs,
    o: &PlanOptions,
    tooling: &wirebend::machine::Tooling,
) -> String {
    let mut taken = Vec::new();
    if curve_args.machine.is_none() {
        taken.push(format!("the built-in machine \"{}\"", tooling.machine.name));
    }
    if o.cell.is_none() {
        taken.push("the built-in cell".to_string());
    }
    if curve_args.material.is_none() {
        taken.push(format!("material {}", tooling.material_name()));
    }
    if curve_args.wire_diameter.is_none() {
        taken.push(format!("{:.2} mm wire", tooling.wire_diameter * 1e3));
    }
    if curve_args.tolerance == defaults::TOLERANCE_MM {
        taken.push(format!("a {:.3} mm tolerance", curve_args.tolerance));
    }
    if matches!(o.hold, Hold::Auto) {
        taken.push("the held end chosen by the planner".to_string());
    }
    if taken.is_empty() {
        return "defaults: none; every choice above was given".to_string();
    }
    format!(
        "defaults: {} (--machine, --cell, --material, --wire-diameter, --tolerance and --hold choose them)",
        taken.join(", ")
    )
}

pub fn run(args: Args) -> Result<ExitCode> {
    run_with(&args.curve, &args.options)
}

fn progress_bar() -> Option<ProgressBar> {
    if !std::io::stderr().is_terminal() {
        return None;
    }
    let pb = ProgressBar::new_spinner();
    pb.set_style(
        ProgressStyle::with_template("{spinner} {elapsed:>3} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    pb.enable_steady_tick(Duration::from_millis(100));
    Some(pb)
}

pub fn run_with(curve_args: &CurveArgs, o: &PlanOptions) -> Result<ExitCode> {
    let started = Instant::now();
    let tooling = curve_args.tooling()?;
    let cell = CellFile::load(o.cell.as_deref())?;
    let hooks = match &o.hooks {
        None => ScriptHooks::default(),
        Some(p) => {
            let text = wirebend::error::read_text(p)?;
            ScriptHooks::from_toml(&text, &p.display().to_string())?
        }
    };
    let settings = settings(curve_args, o, &tooling)?;
    let t = Instant::now();
    let curve = curve_args.read()?;
    let read_time = t.elapsed().as_secs_f64();
    print_curve(&curve, &curve_args.curve);
    let pb = if o.quiet { None } else { progress_bar() };
    let report = |m: &str| {
        if let Some(pb) = &pb {
            pb.set_message(m.to_string());
        }
    };
    let mut settings = settings;
    settings.progress = (!o.quiet).then(|| search_progress(pb.clone(), started));
    let result = plan(&curve, &tooling, &cell, &settings, &report);
    if let Some(pb) = &pb {
        pb.finish_and_clear();
    }
    let mut plan = result.with_context(|| format!("cannot plan {}", curve_args.curve.display()))?;
    plan.stats.phase_seconds.insert("read".into(), read_time);
    let written = write_outputs(&plan, &hooks, &o.output)?;
    print_summary(&plan, &curve, &o.output, &written, o.verbose);
    println!("{}", defaults_line(curve_args, o, &tooling));
    println!("total: {:.2} s", started.elapsed().as_secs_f64());
    Ok(match plan.status {
        Status::Planned => ExitCode::SUCCESS,
        Status::NoPlan => ExitCode::from(2),
        Status::LimitReached => ExitCode::from(super::search::EXIT_LIMIT),
        Status::Rejected => {
            eprintln!(
                "error: internal error (a bug in wirebend): the plan found failed its own verification; it is in {} for the report, not to be run",
                o.output.join("plan.json").display()
            );
            ExitCode::from(1)
        }
    })
}

/// Progress of a long search: on a terminal the spinner's message, otherwise a line on
/// stderr every few seconds (logs of unattended runs show it is alive and how deep).
fn search_progress(pb: Option<ProgressBar>, started: Instant) -> ProgressHook {
    let every = if pb.is_some() {
        Duration::from_millis(200)
    } else {
        Duration::from_secs(5)
    };
    ProgressHook::new(
        every,
        std::sync::Arc::new(move |p: &Progress| {
            let line = format!(
                "searching: {:.0} s, {} prefixes, deepest {} bends{}",
                started.elapsed().as_secs_f64(),
                p.nodes,
                p.deepest,
                p.best_cost
                    .map_or(String::new(), |c| format!(", best cost so far {c:.2}"))
            );
            match &pb {
                Some(pb) => pb.set_message(line),
                None => eprintln!("{line}"),
            }
        }),
    )
}

/// The planner's settings from the command line: units converted and every number
/// checked here, once; an error names the flag.
pub fn settings(
    curve_args: &CurveArgs,
    o: &PlanOptions,
    tooling: &wirebend::machine::Tooling,
) -> Result<Settings> {
    if !(o.time_limit.is_finite() && o.time_limit > 0.0 && o.time_limit < 1e7) {
        anyhow::bail!("--time-limit must be a positive number of seconds, under 1e7");
    }
    let params = curve_args.params(tooling)?;
    let settings = Settings {
        tolerance: curve_args.tolerance * 1e-3,
        fit: curve_args.fit_options(),
        grip_allowance: params.grip_allowance,
        free_end_margin: params.free_end_margin,
        merge_short: params.merge_short,
        hold: match o.hold {
            Hold::Start => HoldChoice::Start,
            Hold::End => HoldChoice::End,
            Hold::Auto => HoldChoice::Auto,
        },
        seed: o.seed,
        time_limit: Duration::from_secs_f64(o.time_limit),
        best: o.best,
        motion_attempts: o.motion_attempts,
        grasp_spacing: o.grasp_spacing * 1e-3,
        roll_step: o.roll_step.to_radians(),
        max_lift: o.max_lift.map(f64::to_radians),
        regrasp: !o.no_regrasp,
        refine_fit: !o.no_refine,
        direction: None,
        robot_motion: o.robot_motion.into(),
        progress: None,
        ..Settings::default()
    };
    settings.validate().map_err(|(setting, why)| {
        let flag = match setting {
            Setting::Tolerance => "--tolerance",
            Setting::GripAllowance => "--grip-allowance",
            Setting::FreeEndMargin => "--free-end-margin",
            Setting::GraspSpacing => "--grasp-spacing",
            Setting::RollStep => "--roll-step",
            Setting::MaxLift => "--max-lift",
            Setting::TimeLimit => "--time-limit",
        };
        anyhow::anyhow!("{flag}: {why}")
    })?;
    Ok(settings)
}

/// Writes a run's files: every one is rendered first, so a failure writes none, and
/// each is written atomically. A complete plan gets plan.json, bends.csv, plan.html,
/// machine.txt and robot.script; any other (no plan, time limit, rejected) gets
/// plan.json with the reasons, bends.csv and plan.html, and the programs an earlier run
/// left in the directory are removed, so no program stands next to a plan it is not from.
/// Whether `dir` holds a plan that was planned (a good plan a failed run must keep).
fn holds_a_plan(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("plan.json"))
        .ok()
        .and_then(|text| wirebend::plan::verify::parse(&text, "plan.json").ok())
        .is_some_and(|p| p.status == Status::Planned)
}

pub fn write_outputs(plan: &Plan, hooks: &ScriptHooks, dir: &Path) -> Result<Vec<&'static str>> {
    let named = plan.clone().named(hooks);
    let plan = &named;
    // A run that found no plan never replaces one that did: its report goes beside it.
    if plan.status != Status::Planned && holds_a_plan(dir) {
        super::set_writer::write_set(dir, &[("plan.failed.json", plan_json(plan))], &[])?;
        return Ok(vec!["plan.failed.json"]);
    }
    let mut files = vec![
        ("plan.json", plan_json(plan)),
        ("bends.csv", bends_csv(plan)),
    ];
    // A plan too large for a page is still written, and the run's report with it.
    match viewer_html(plan) {
        Ok(page) => files.push(("plan.html", page)),
        Err(e) => println!("note: plan.html is not written: {e}"),
    }
    let programs = ["machine.txt", "robot.script"];
    let mut remove: Vec<&str> = vec!["plan.failed.json"];
    if plan.status == Status::Planned {
        files.push(("machine.txt", machine_program(plan)));
        files.push(("robot.script", urscript(plan, hooks)?));
    } else {
        remove.extend(programs);
    }
    super::set_writer::write_set(dir, &files, &remove)?;
    Ok(files.iter().map(|f| f.0).collect())
}

/// The wire's own weight: the longest stretch the gripper holds out unsupported (either
/// side of a grasp, as when the robot moves the wire between bends) hangs w·L⁴/(8EI) at
/// its end. Said when it is more than the tolerance (always with `verbose`): the
/// moves out of the machine keep that much more clearance from the cell, but the plan's
/// shapes are rigid, so the real wire lies lower there.
fn sag_line(plan: &wirebend::plan::document::Plan, verbose: bool) -> Option<String> {
    let material = plan.material.as_ref()?;
    let set = &plan.bend_set;
    let (s, arm) = plan
        .grasps
        .iter()
        .map(|g| (g.s, g.s.max(set.stock_length - g.s)))
        .max_by(|a, b| a.1.total_cmp(&b.1))?;
    let sag = material.cantilever_sag(set.wire_diameter, arm);
    let tolerance = plan.input.tolerance.unwrap_or(f64::INFINITY);
    (verbose || sag > tolerance).then(|| {
        format!(
            "sag: held {:.1} mm from the held end, up to {:.1} mm of wire stands out from the gripper and its end hangs up to {:.2} mm under its own weight ({}); moves out of the machine keep that much more clearance from the cell{}",
            s * 1e3,
            arm * 1e3,
            sag * 1e3,
            material.name,
            if sag > tolerance {
                format!("; more than the {:.3} mm tolerance, so expect the wire that far below the plan's rigid shape while it is moved", tolerance * 1e3)
            } else {
                String::new()
            }
        )
    })
}

fn print_summary(
    plan: &Plan,
    curve: &wirebend::shape::Curve,
    dir: &Path,
    written: &[&str],
    verbose: bool,
) {
    let set = &plan.bend_set;
    let sharp = plan
        .input
        .notes
        .iter()
        .any(|n| n.starts_with("sharp corner"));
    let fit = match plan.input.fit {
        wirebend::bend::FitMethod::Minimax => format!(
            "the bent wire and the curve stay within {:.3} mm of each other{}",
            plan.input.fit_error * 1e3,
            if sharp {
                " away from its sharp corners"
            } else {
                ""
            }
        ),
        wirebend::bend::FitMethod::Rdp => format!(
            "the simplified polyline (RDP) stays within {:.3} mm of the curve",
            plan.input.fit_error * 1e3
        ),
    };
    println!(
        "bends: {}; {fit}; the robot holds the end at the curve's {}",
        set.bends.len(),
        match plan.input.held_end {
            wirebend::plan::document::HeldEnd::Start => "first point",
            wirebend::plan::document::HeldEnd::End => "last point (the curve is bent from its end)",
        }
    );
    for note in &plan.input.notes {
        println!("note: {note}");
    }
    println!("cut: {}", wirebend::export::cut_text(set));
    println!(
        "wire: {:.1} mm of {:.2} mm wire{}",
        set.stock_length * 1e3,
        set.wire_diameter * 1e3,
        match &plan.material {
            Some(m) => {
                let over = plan
                    .sequence
                    .first()
                    .map(|s| {
                        format!(
                            " (bend {} of {:.1}° is wound to {:.2}°)",
                            s.bend + 1,
                            s.expected_angle.abs().to_degrees(),
                            s.commanded_angle.abs().to_degrees()
                        )
                    })
                    .unwrap_or_default();
                format!(
                    ", {}: every bend over-bent for its springback{over}",
                    m.name
                )
            }
            None => ", no material given: bends are not compensated for springback".into(),
        }
    );
    let order: Vec<String> = plan
        .sequence
        .iter()
        .map(|s| (s.bend + 1).to_string())
        .collect();
    match plan.status {
        Status::Planned => print_planned(plan, curve, &order, verbose),
        Status::NoPlan | Status::LimitReached | Status::Rejected => {
            print_failure(plan, curve, &order, verbose)
        }
    }
    print_files(plan, dir, written, verbose);
}

/// "bend 3" or "bends 1, 2 and 4", numbered as in bends.csv.
fn bends_of(steps: &[wirebend::plan::document::PlanStep]) -> String {
    let names: Vec<String> = steps.iter().map(|s| (s.bend + 1).to_string()).collect();
    match names.len() {
        0 => String::new(),
        1 => format!("bend {}", names[0]),
        _ => format!(
            "bends {} and {}",
            names[..names.len() - 1].join(", "),
            names[names.len() - 1]
        ),
    }
}

/// The order, and how the punch turns for each bend.
fn print_order(plan: &Plan, order: &[String]) {
    let turning = |d: wirebend::sim::Direction| -> Vec<wirebend::plan::document::PlanStep> {
        plan.sequence
            .iter()
            .filter(|s| s.direction == d)
            .cloned()
            .collect()
    };
    let ccw = turning(wirebend::sim::Direction::Positive);
    let cw = turning(wirebend::sim::Direction::Negative);
    let mut how = Vec::new();
    if !ccw.is_empty() {
        how.push(format!("counter-clockwise for {}", bends_of(&ccw)));
    }
    if !cw.is_empty() {
        how.push(format!(
            "clockwise for {} (the wire turned over)",
            bends_of(&cw)
        ));
    }
    let lifted: Vec<wirebend::plan::document::PlanStep> = plan
        .sequence
        .iter()
        .filter(|s| s.choice == wirebend::plan::document::Rotation::Lift)
        .cloned()
        .collect();
    println!(
        "order: {} (numbered from the held end, as in bends.csv); the punch turns {}{}",
        order.join(", "),
        how.join(", "),
        if lifted.is_empty() {
            String::new()
        } else {
            format!(
                "; {} turned by lifting the wire instead of twisting it",
                bends_of(&lifted)
            )
        }
    );
}

/// Where the gripper holds the wire, grasp by grasp.
fn print_gripper(plan: &Plan) {
    let n = plan.sequence.len();
    let holds: Vec<String> = plan
        .grasps
        .iter()
        .enumerate()
        .map(|(k, g)| {
            let until = plan.grasps.get(k + 1).map_or(n, |next| next.from_step);
            let steps = &plan.sequence[g.from_step.min(n)..until.min(n)];
            // A regrasp at the same place changes how the hand sits round the wire.
            let turned = match k.checked_sub(1).map(|p| &plan.grasps[p]) {
                Some(p) if (p.s - g.s).abs() < 0.05e-3 => {
                    let d = (g.roll - p.roll).to_degrees().rem_euclid(360.0);
                    let d = if d > 180.0 { d - 360.0 } else { d };
                    let over = if p.flipped != g.flipped {
                        ", the gripper turned over"
                    } else {
                        ""
                    };
                    format!(" (approached {d:+.0}° about the wire from before{over})")
                }
                _ => String::new(),
            };
            format!(
                "{:.1} mm from the held end{turned} for {}",
                g.s * 1e3,
                bends_of(steps)
            )
        })
        .collect();
    println!(
        "gripper: holds the wire {}{}",
        holds.join(", then "),
        if plan.grasps.len() == 1 {
            " (one grasp throughout)"
        } else {
            ""
        }
    );
}

/// The summary of a plan made: order, gripper, robot moves, cycle, shape.
fn print_planned(plan: &Plan, curve: &wirebend::shape::Curve, order: &[String], verbose: bool) {
    print_order(plan, order);
    print_gripper(plan);
    let kinds = |k: LegKind| plan.motions.iter().filter(|m| m.kind == k).count();
    let mut moves = vec![plural(
        kinds(LegKind::Pull),
        "pull through the rollers",
        "pulls through the rollers",
    )];
    moves.push(plural(
        kinds(LegKind::PickAndPlace),
        "re-placement (lift out, move, place again)",
        "re-placements (lift out, move, place again)",
    ));
    moves.push(plural(
        kinds(LegKind::Regrasp),
        "regrasp while the machine holds the wire",
        "regrasps while the machine holds the wire",
    ));
    println!("robot: {}", moves.join(", "));
    let program = wirebend::plan::program::plan_program(plan);
    println!(
        "cycle time: about {:.0} s{}",
        plan.stats.cycle_time,
        program
            .map(|p| format!(
                " (robot program: {} in {} mode, from home and back)",
                plural(p.commands, "move", "moves"),
                plan.robot_motion
            ))
            .unwrap_or_default()
    );
    let mut shape = match &plan.final_shape.measure {
        Some(m) => shape_sentence(m, plan, curve),
        None => format!(
            "shape: the finished part is predicted within {:.3} mm of the bend set's shape",
            plan.final_shape.deviation_max * 1e3
        ),
    };
    if let Some(e) = &plan.final_shape.envelope {
        shape += &format!(
            "; {:.0} % of real parts within {:.3} mm of that (±{:.1} % at 95 % confidence, {} samples), with bend angles scattering {:.2}° about the material's springback",
            e.confidence * 100.0,
            e.deviation * 1e3,
            e.precision * 100.0,
            e.samples,
            e.sigma_deg
        );
    }
    println!("{shape}");
    if let Some(line) = sag_line(plan, verbose) {
        println!("{line}");
    }
    if verbose {
        print_planned_details(plan, program);
    }
}

/// `--verbose`'s figures of a plan made: the program's time against the plan's, each
/// grasp, the simulation's fidelity.
fn print_planned_details(plan: &Plan, program: Option<wirebend::plan::program::ProgramSummary>) {
    if let Some(p) = program {
        let planned: f64 = plan
            .motions
            .iter()
            .map(|m| m.t.last().copied().unwrap_or(0.0))
            .chain(
                plan.home
                    .iter()
                    .flat_map(|h| [&h.out, &h.back].map(|l| l.t.last().copied().unwrap_or(0.0))),
            )
            .sum();
        println!(
            "robot program: the arm moves {:.1} s as programmed, {planned:.1} s as planned",
            p.arm_seconds
        );
    }
    for (k, g) in plan.grasps.iter().enumerate() {
        println!(
            "grasp {}: candidate {} at s = {:.1} mm, approach {:.0}° about the wire{}, arm posture {} (IK branch)",
            k + 1,
            g.index,
            g.s * 1e3,
            g.roll.to_degrees(),
            if g.flipped { ", gripper turned" } else { "" },
            g.branch
        );
    }
    println!(
        "fidelity: the simulated wire is within {:.2e} mm of the bend set's exact shape; mean distance to the curve {:.3} mm",
        plan.final_shape.vs_bend_set.unwrap_or(f64::NAN) * 1e3,
        plan.final_shape.deviation_mean * 1e3
    );
}

/// The verdict of a failed run and what blocked it.
fn print_failure(plan: &Plan, curve: &wirebend::shape::Curve, order: &[String], verbose: bool) {
    println!(
        "{}",
        match plan.status {
            Status::NoPlan =>
                "no plan exists: no bend order can be made (the search ran to its end, so a longer --time-limit would not help)",
            Status::LimitReached =>
                "no plan found within the time limit: the search had not finished, so a longer --time-limit may find one",
            _ => "a plan was found but failed its own verification (a bug in wirebend)",
        }
    );
    if !order.is_empty() {
        println!("longest feasible start: bends {}", order.join(", "));
    }
    if let Some(b) = &plan.blocked {
        let near = bend_line(plan, curve, b.bend)
            .map_or(String::new(), |l| format!(" (near input line {l})"));
        println!("blocked at bend {}{near}: {}", b.bend + 1, b.reason);
        if !verbose && b.counts.iter().any(|c| !c.is_empty()) {
            println!(
                "(--verbose lists, bend by bend, what blocked it how often; plan.json keeps them in blocked.counts)"
            );
        }
        for (i, counts) in b.counts.iter().enumerate().filter(|_| verbose) {
            if counts.is_empty() {
                continue;
            }
            let parts: Vec<String> = counts.iter().map(|(k, v)| format!("{k} ×{v}")).collect();
            println!("  bend {}: {}", i + 1, parts.join(", "));
        }
    }
}

/// The planner's phases (with `--verbose`) and the files written.
fn print_files(plan: &Plan, dir: &Path, written: &[&str], verbose: bool) {
    if verbose {
        let phases: Vec<String> = plan
            .stats
            .phase_seconds
            .iter()
            .map(|(k, v)| format!("{k} {:.1} ms", v * 1e3))
            .collect();
        println!(
            "planning: {} ({} orders' starts tried, {} bend checks)",
            phases.join(", "),
            plan.stats.prefixes,
            plan.stats.checks
        );
    }
    println!("files in {}:", dir.display());
    for name in written {
        let what = match *name {
            "plan.json" => format!(
                "the plan (verify it again with: wirebend check {})",
                dir.join("plan.json").display()
            ),
            "bends.csv" => "the bend table: feed, rotation and angle of each bend (LRA)".into(),
            "plan.html" => "a 3D viewer of the plan: open it in a web browser".into(),
            "machine.txt" => "the bending machine's program".into(),
            "robot.script" => "the robot's URScript program (docs/robot-program.md)".into(),
            "plan.failed.json" => {
                "this run's report: no plan was found, so the plan already in this folder and its programs were left as they were".into()
            }
            other => other.to_string(),
        };
        println!("  {name:<13} {what}");
    }
}

/// The shape measure in a shop's words: how close both ways and where, what the sharp
/// corners cost, the length, and what to cut off.
fn shape_sentence(
    m: &wirebend::bend::fit::ShapeMeasure,
    plan: &Plan,
    curve: &wirebend::shape::Curve,
) -> String {
    let desired = &plan.input.desired;
    let worst = desired
        .get(m.worst_index)
        .map(wirebend::plan::document::vec3);
    let line = worst.and_then(|w| {
        curve
            .points
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.distance(w).total_cmp(&b.1.distance(w)))
            .map(|(i, _)| curve.lines[i])
    });
    let side = match m.worst_side {
        wirebend::bend::fit::Side::Drawn => "your curve is farthest from the part",
        wirebend::bend::fit::Side::Part => "the part is farthest from your curve",
    };
    let mut s = format!(
        "shape: the finished part is predicted within {:.3} mm of your curve both ways (tolerance {:.3} mm{})",
        m.worst() * 1e3,
        m.tolerance * 1e3,
        line.filter(|_| m.worst() > 1e-6)
            .map(|l| format!("; {side} near input line {l}"))
            .unwrap_or_default()
    );
    if let Some(largest) = m.corners.iter().max_by(|a, b| a.cut.total_cmp(&b.cut)) {
        let many = if m.corners.len() == 1 { "" } else { "s" };
        let kind = if plan.input.tight_turns {
            format!("corner{many} (drawn sharp, or turned tighter than the wire)")
        } else {
            format!("sharp corner{many}")
        };
        s += &format!(
            ", except that the bend radius rounds its {} {kind} by up to {:.3} mm",
            m.corners.len(),
            largest.cut * 1e3
        );
    }
    let set = &plan.bend_set;
    s += &format!(
        "; {:.1} mm of wire between your first and last point ({:.1} mm expected), plus {:.1} mm to hold before it{}",
        m.part_length * 1e3,
        m.expected_length * 1e3,
        set.grip_allowance * 1e3,
        if set.trim_allowance > 0.0 {
            format!(
                " and {:.1} mm to cut off after it",
                set.trim_allowance * 1e3
            )
        } else {
            String::new()
        }
    );
    s
}

fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}
