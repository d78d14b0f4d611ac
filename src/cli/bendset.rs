use super::common::{CurveArgs, SHAPE_CHORD_ERROR, write_file};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::bend::{forward_chain, lra_csv, lra_table};
use wirebend::geom::{deviation, polyline_length};

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub curve: CurveArgs,
    /// Write the bend set as JSON (SI units; see docs/bendset-format.md).
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Write the LRA table as CSV (mm, degrees).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<ExitCode> {
    let tooling = args.curve.tooling()?;
    let (curve, fc, params) = args.curve.bend_set(&tooling)?;
    let set = &fc.built.bend_set;
    println!(
        "wire: d = {:.3} mm, bend radius R = {:.3} mm, grip allowance {:.3} mm, minimum flange {:.3} mm",
        set.wire_diameter * 1e3,
        set.bend_radius * 1e3,
        set.grip_allowance * 1e3,
        params.min_flange * 1e3
    );
    match &tooling.material {
        Some(m) => println!(
            "material: {} — springback compensated: each bend commands its angle plus the springback (A cmd), and the released arc is wider (CLR)",
            m.name
        ),
        None => {
            println!("material: none — bends command their own angles (no springback compensation)")
        }
    }
    println!("{}:", super::common::count(set.bends.len(), "bend"));
    print!("{}", lra_table(set));
    println!(
        "stock: {:.3} mm (grip allowance {:.3} mm + curve + trim allowance {:.3} mm)",
        set.stock_length * 1e3,
        set.grip_allowance * 1e3,
        set.trim_allowance * 1e3
    );
    if set.trim_allowance > 0.0 {
        println!(
            "note: the free end is {:.3} mm shorter than the minimum flange plus the {:.1} mm free-end margin; cut {:.3} mm extra stock and trim it after bending",
            set.trim_allowance * 1e3,
            params.free_end_margin * 1e3,
            set.trim_allowance * 1e3
        );
    }
    let shape = forward_chain(set).sample_points(SHAPE_CHORD_ERROR);
    let dev = deviation(&curve.points, &shape);
    println!(
        "final shape vs input: max {:.4} mm (at input line {}), mean {:.4} mm; shape length {:.3} mm",
        dev.max * 1e3,
        curve.lines[dev.worst_index],
        dev.mean * 1e3,
        polyline_length(&shape) * 1e3
    );
    if let Some(path) = &args.json {
        write_file(path, &(serde_json::to_string_pretty(set)? + "\n"))?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.csv {
        write_file(path, &lra_csv(set))?;
        println!("wrote {}", path.display());
    }
    Ok(ExitCode::SUCCESS)
}
