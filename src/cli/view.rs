use super::common::{count, write_file};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::export::viewer_page;

#[derive(clap::Args)]
pub struct Args {
    /// A plan written by `wirebend plan` (plan.json).
    pub plan: PathBuf,
    /// The page to write (default: plan.html next to the plan).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

/// Writes the plan's page after running `check`'s verification on it: a plan that fails
/// gets its page too, with every violation listed in red, ticked on the timeline and
/// marked in the scene, opening at the first, and the command exits 2.
pub fn run(args: Args) -> Result<ExitCode> {
    // Verified as `check` verifies it: the curve re-read, the set compared.
    let super::check::Examined { plan, report, .. } =
        super::check::examine(&super::check::Args::of(&args.plan), &mut |line| {
            eprintln!("{line}")
        })?;
    let out = args
        .output
        .unwrap_or_else(|| args.plan.with_file_name("plan.html"));
    let page = match viewer_page(&plan, &report.violations) {
        Ok(page) => page,
        // A plan broken past drawing still exits as `check` does, with its violations.
        Err(e) if !report.violations.is_empty() => {
            for v in report.violations.iter().take(10) {
                println!("violation: {v}");
            }
            println!(
                "no page written: the plan fails check ({}) and cannot be drawn: {e}",
                count(report.violations.len(), "violation")
            );
            return Ok(ExitCode::from(2));
        }
        Err(e) => return Err(e.into()),
    };
    write_file(&out, &page)?;
    if report.violations.is_empty() {
        println!(
            "wrote {} (open it in a browser; it works offline)",
            out.display()
        );
        // A plan that records no solution exits as `check` exits on it.
        return Ok(match super::check::incomplete(plan.status) {
            Some((why, code)) => {
                println!("not a plan to run: {why}");
                ExitCode::from(code)
            }
            None => ExitCode::SUCCESS,
        });
    }
    for v in report.violations.iter().take(10) {
        println!("violation: {v}");
    }
    println!(
        "wrote {}: the plan fails check ({}), marked in red in the page; do not run it",
        out.display(),
        count(report.violations.len(), "violation")
    );
    Ok(ExitCode::from(2))
}
