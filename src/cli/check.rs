use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::plan::document::Status;
use wirebend::plan::verify::{CHECK_RESOLUTION, verify};

#[derive(clap::Args)]
pub struct Args {
    /// A plan written by `wirebend plan` (plan.json).
    pub plan: PathBuf,
    /// Check against the wire the cell really has (bundled name, TOML file or `none`)
    /// instead of the material embedded in the plan: every commanded angle is re-derived
    /// from its springback law, so a plan made for another wire fails.
    #[arg(long, value_name = "NAME|FILE")]
    pub material: Option<String>,
}

/// Exit 0 only for a complete plan without violations; 2 for violations or a plan that
/// records no plan (as `plan` exits), 3 for one stopped by its time limit, 1 when it
/// cannot be read or was rejected by the planner's own verification.
pub fn run(args: Args) -> Result<ExitCode> {
    let mut plan = super::common::read_plan(&args.plan)?;
    if let Some(given) = super::common::material_arg(args.material.as_deref())? {
        let name = |m: &Option<wirebend::material::Material>| {
            m.as_ref().map_or("none".to_string(), |m| m.name.clone())
        };
        if given != plan.material {
            println!(
                "checking against material {} (the plan was made for {})",
                name(&given),
                name(&plan.material)
            );
        }
        plan.material = given;
    }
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
    for v in &report.violations {
        println!("violation: {v}");
    }
    let incomplete = match plan.status {
        Status::Planned => None,
        Status::NoPlan => Some(("no plan exists for this part: nothing to run", 2)),
        Status::LimitReached => Some((
            "the planner stopped at its time limit: nothing to run",
            super::search::EXIT_LIMIT,
        )),
        Status::Rejected => Some((
            "the planner rejected this plan (it failed its own verification): never run it",
            1,
        )),
    };
    if let Some((why, code)) = incomplete {
        println!(
            "not a plan to run: {why}{}",
            if report.violations.is_empty() {
                String::new()
            } else {
                format!(
                    " ({})",
                    super::common::count(report.violations.len(), "violation")
                )
            }
        );
        return Ok(ExitCode::from(code));
    }
    if report.violations.is_empty() {
        println!("ok: no violations");
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{}",
        super::common::count(report.violations.len(), "violation")
    );
    Ok(ExitCode::from(2))
}
