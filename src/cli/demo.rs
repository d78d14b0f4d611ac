use super::plan::run_with;
use anyhow::Result;
use clap::Parser;
use std::path::PathBuf;
use std::process::ExitCode;

/// The bundled demo shape: a 3D polygon with five bends (mm).
const DEMO_CURVE: &str = include_str!("../../examples/polygon3d.csv");

/// `plan`'s own arguments, so the demo takes every default from the one place that
/// defines them.
#[derive(clap::Parser)]
struct PlanCommand {
    #[command(flatten)]
    args: super::plan::Args,
}

#[derive(clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(short, long, default_value = "out")]
    pub output: PathBuf,
}

/// Plans the bundled 3D polygon with every default into the output directory (the
/// curve is written there too, so the plan's source is a real file).
pub fn run(args: Args) -> Result<ExitCode> {
    std::fs::create_dir_all(&args.output)
        .map_err(|e| anyhow::anyhow!("cannot create {}: {e}", args.output.display()))?;
    super::common::write_file(&args.output.join("demo-curve.csv"), DEMO_CURVE)?;
    let curve_path = args.output.join("demo-curve.csv");
    let parsed = PlanCommand::try_parse_from([
        "plan".as_ref(),
        curve_path.as_os_str(),
        "--output".as_ref(),
        args.output.as_os_str(),
    ])?;
    let (curve, options) = (parsed.args.curve, parsed.args.options);
    run_with(&curve, &options)
}
