use super::common::write_file;
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::export::viewer_html;
use wirebend::plan::verify::parse;

#[derive(clap::Args)]
pub struct Args {
    /// A plan written by `wirebend plan` (plan.json).
    pub plan: PathBuf,
    /// The page to write (default: plan.html next to the plan).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<ExitCode> {
    let text = std::fs::read_to_string(&args.plan)
        .with_context(|| format!("cannot read {}", args.plan.display()))?;
    let plan = parse(&text, &args.plan.display().to_string())?;
    let out = args
        .output
        .unwrap_or_else(|| args.plan.with_file_name("plan.html"));
    write_file(&out, &viewer_html(&plan)?)?;
    println!(
        "wrote {} (open it in a browser; it works offline)",
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}
