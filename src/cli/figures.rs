use super::common::write_file;
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::export::figures::{bend_table_figure, curve_figure, sequence_figure};

#[derive(clap::Args)]
pub struct Args {
    /// A plan written by `wirebend plan` (plan.json).
    pub plan: PathBuf,
    /// Output directory (default: next to the plan): curve.svg, sequence.svg and bends.svg.
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<ExitCode> {
    let plan = match super::check::verified_plan(&args.plan, false)? {
        Ok(plan) => plan,
        Err(why) => {
            eprintln!("error: {why}");
            return Ok(ExitCode::from(2));
        }
    };
    let dir = args
        .output
        .unwrap_or_else(|| super::common::folder_of(&args.plan));
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    write_file(&dir.join("curve.svg"), &curve_figure(&plan))?;
    write_file(&dir.join("sequence.svg"), &sequence_figure(&plan))?;
    write_file(&dir.join("bends.svg"), &bend_table_figure(&plan))?;
    println!(
        "wrote {}, {} and {}",
        dir.join("curve.svg").display(),
        dir.join("sequence.svg").display(),
        dir.join("bends.svg").display()
    );
    Ok(ExitCode::SUCCESS)
}
