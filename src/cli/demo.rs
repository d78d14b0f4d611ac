use super::common::CurveArgs;
use super::plan::{Hold, PlanOptions, run_with};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;

/// The bundled demo shape: a 3D polygon with five bends (mm).
const DEMO_CURVE: &str = include_str!("../../examples/polygon3d.csv");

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
    let curve = CurveArgs {
        curve: args.output.join("demo-curve.csv"),
        units: None,
        tolerance: 1.0,
        wire_diameter: 1.6,
        grip_allowance: 100.0,
        merge_short: false,
    };
    let options = PlanOptions {
        machine: None,
        cell: None,
        hooks: None,
        hold: Hold::Auto,
        seed: 1,
        time_limit: 60.0,
        best: false,
        motion_attempts: 8,
        grasp_spacing: 20.0,
        roll_step: 15.0,
        max_lift: None,
        output: args.output,
    };
    run_with(&curve, &options)
}
