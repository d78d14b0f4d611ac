use super::common::write_file;
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(clap::Args)]
pub struct Args {
    /// Machine description (TOML); defaults to the paper's machine.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Write the machine as TOML to this file (a starting point for your own machine).
    #[arg(long)]
    pub dump: Option<PathBuf>,
    /// Wire diameter for the derived quantities (mm).
    #[arg(long, default_value_t = wirebend::plan::planner::defaults::WIRE_DIAMETER_MM)]
    pub wire_diameter: f64,
}

pub fn run(args: Args) -> Result<ExitCode> {
    let m = wirebend::machine::Machine::load(args.machine.as_deref())?;
    if let Some(path) = &args.dump {
        write_file(path, &m.to_toml())?;
        println!("wrote {}", path.display());
        return Ok(ExitCode::SUCCESS);
    }
    let d = args.wire_diameter * 1e-3;
    if !(d.is_finite() && d > 0.0) {
        anyhow::bail!("--wire-diameter must be a positive number of mm");
    }
    println!("machine: {}", m.name);
    println!(
        "rollers: centre r = {:.2} mm, die/punch r = {:.2} mm, centre distance {:.2} mm, height {:.1} mm, bending plane {:.2} mm above the base",
        m.rollers.centre_radius_mm,
        m.rollers.side_radius_mm,
        m.rollers.centre_distance_mm,
        m.rollers.height_mm,
        m.rollers.plane_height_mm
    );
    println!(
        "punch: zero {:.1}°, travel {:.1}°..{:.1}°; drive {} steps × {} microsteps × {:.0}:1 = {:.1} microsteps/°",
        m.punch.zero_deg,
        m.punch.min_deg,
        m.punch.max_deg,
        m.drive.steps_per_revolution,
        m.drive.microsteps,
        m.drive.gear_ratio,
        m.steps_per_radian() * std::f64::consts::PI / 180.0
    );
    println!("for a {:.2} mm wire:", args.wire_diameter);
    let t = wirebend::machine::Tooling::new(m.clone(), d)?;
    println!(
        "  bend radius R = r_c + d/2 = {:.3} mm",
        t.bend_radius * 1e3
    );
    println!("  minimum flange = {:.3} mm", t.min_flange * 1e3);
    println!(
        "  plate angle of a straight wire (punch home offset) = {:.3}°",
        t.straight_plate_angle.to_degrees()
    );
    println!(
        "body parts: {}",
        m.body
            .iter()
            .map(|p| p.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(ExitCode::SUCCESS)
}
