use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::export::ScriptHooks;

#[derive(clap::Args)]
pub struct Args {
    /// A plan written by `wirebend plan` (plan.json); it must pass `check`.
    pub plan: PathBuf,
    /// Output directory (default: the plan's own): plan.json, bends.csv, plan.html,
    /// machine.txt and robot.script.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
    /// Write robot.script with these hooks (TOML, docs/machine-protocol.md) instead of
    /// the ones the plan records: the plan then gets a new id, in every file.
    #[arg(long)]
    pub hooks: Option<PathBuf>,
    /// Write robot.script in this motion mode instead of the plan's: the plan is
    /// verified again as that mode executes it, and gets a new id.
    #[arg(long, value_enum)]
    pub robot_motion: Option<super::plan::MotionMode>,
}

/// Writes a verified plan's whole set again: the same files `plan` wrote, byte for
/// byte when the hooks are the plan's own.
pub fn run(args: Args) -> Result<ExitCode> {
    // The set is what export writes again: only plan.json must verify.
    let mut plan = match super::check::verified_plan(&args.plan, true)? {
        Ok(plan) => plan,
        Err(why) => {
            eprintln!("error: {why}");
            return Ok(ExitCode::from(2));
        }
    };
    let before = plan.id.clone();
    if before.as_deref().is_some_and(|id| id != plan.content_id()) {
        println!(
            "note: {} changed after it was written (its content no longer gives its id); it passes check, so it is written again with a new id",
            args.plan.display()
        );
    }
    if let Some(mode) = args.robot_motion {
        plan.robot_motion = mode.into();
        let report = wirebend::plan::verify::verify(&plan);
        if !report.violations.is_empty() {
            eprintln!(
                "error: executed in {} mode, the plan fails check: {}; plan again with --robot-motion {}",
                plan.robot_motion,
                report.messages().join("; "),
                plan.robot_motion
            );
            return Ok(ExitCode::from(2));
        }
    }
    let hooks = match (&args.hooks, &plan.hooks) {
        (Some(path), _) => {
            let text = wirebend::error::read_text(path)?;
            ScriptHooks::from_toml(&text, &path.display().to_string())?
        }
        (None, Some(h)) => h.clone(),
        (None, None) => anyhow::bail!(
            "{} records no hooks for its robot program: give them with --hooks FILE",
            args.plan.display()
        ),
    };
    let dir = args
        .output
        .unwrap_or_else(|| super::common::folder_of(&args.plan));
    let written = super::plan::write_outputs(&plan, &hooks, &dir)?;
    let id = plan.named(&hooks).id.unwrap_or_default();
    println!(
        "wrote plan {id} to {}: {}",
        dir.display(),
        written.join(", ")
    );
    Ok(ExitCode::SUCCESS)
}
