use super::common::write_file;
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::export::viewer_html;

#[derive(clap::Args)]
pub struct Args {
    /// A plan written by `wirebend plan` (plan.json).
    pub plan: PathBuf,
    /// The page to write (default: plan.html next to the plan).
    #[arg(short, long)]
    pub output: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<ExitCode> {
    let plan = match super::common::read_verified_plan(&args.plan)? {
        Ok(plan) => plan,
        Err(why) => {
            eprintln!("error: {}", why.0);
            return Ok(ExitCode::from(2));
        }
    };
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
