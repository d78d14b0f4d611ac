use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::plan::document::Status;
use wirebend::plan::verify::{CHECK_RESOLUTION, verify};

#[derive(clap::Args)]
pub struct Args {
    /// A plan written by `wirebend plan` (plan.json).
    pub plan: PathBuf,
}

/// Exit 0 when the plan holds, 2 when it has violations, 1 when it cannot be read.
pub fn run(args: Args) -> Result<ExitCode> {
    let plan = super::common::read_plan(&args.plan)?;
    let t = std::time::Instant::now();
    let report = verify(&plan);
    println!(
        "checked {}: {} bends re-simulated, {} motions, {} configurations at {:.1} mm resolution, final shape {:.3} mm from the input ({:.0} ms)",
        args.plan.display(),
        report.bends_simulated,
        report.motions_checked,
        report.configurations_checked,
        CHECK_RESOLUTION * 1e3,
        report.deviation_max * 1e3,
        t.elapsed().as_secs_f64() * 1e3
    );
    if plan.status != Status::Planned {
        println!(
            "note: the plan records no complete solution ({:?})",
            plan.status
        );
    }
    if report.violations.is_empty() {
        println!("ok: no violations");
        return Ok(ExitCode::SUCCESS);
    }
    for v in &report.violations {
        println!("violation: {v}");
    }
    println!("{} violations", report.violations.len());
    Ok(ExitCode::from(2))
}
