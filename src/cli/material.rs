use super::common::write_file;
use anyhow::{Context, Result};
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::machine::{Machine, Tooling};
use wirebend::material::{Direction, LawSpec, Material};

#[derive(clap::Args)]
pub struct Args {
    /// List the bundled materials.
    #[arg(long)]
    pub list: bool,
    /// Print a material (bundled name or TOML file) and its springback on the machine.
    #[arg(long, value_name = "NAME|FILE")]
    pub show: Option<String>,
    /// Write a material as TOML: `--dump NAME FILE` (a starting point for your own).
    #[arg(long, num_args = 2, value_names = ["NAME", "FILE"])]
    pub dump: Option<Vec<String>>,
    /// Machine for `--show` (TOML); defaults to the compiled-in machine.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Wire diameter for `--show` (mm); default: the material's nominal diameter.
    #[arg(long)]
    pub wire_diameter: Option<f64>,
}

pub fn run(args: Args) -> Result<ExitCode> {
    if let Some(v) = &args.dump {
        let m = Material::resolve(&v[0])?;
        let path = PathBuf::from(&v[1]);
        write_file(&path, &m.to_toml())?;
        println!("wrote {} ({})", path.display(), m.name);
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(name) = &args.show {
        let m = Material::resolve(name)?;
        show(&m, &args)?;
        return Ok(ExitCode::SUCCESS);
    }
    if !args.list {
        anyhow::bail!("give --list, --show NAME|FILE or --dump NAME FILE");
    }
    println!(
        "bundled materials (--material NAME; the default is the galvanised steel for the wire's diameter):"
    );
    for m in Material::bundled() {
        println!(
            "  {:<22} {:.2}–{:.2} mm  E {:.0} GPa, σ_y {:.0} MPa, strain ≤ {:.0} %  {}",
            m.name,
            m.diameter_mm[0],
            m.diameter_mm[1],
            m.youngs_modulus_gpa,
            m.yield_stress_mpa,
            m.max_strain * 100.0,
            m.description
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn law_text(spec: &LawSpec) -> String {
    match spec {
        LawSpec::None {} => "none (keeps the wound angle)".into(),
        LawSpec::Physics {} => {
            "physics (elastic unloading of an elastic–plastic round section)".into()
        }
        LawSpec::Linear { gain, offset_deg } => {
            format!("linear: released = {gain} × commanded − {offset_deg}°")
        }
        LawSpec::Table { points_deg } => format!("table of {} measured points", points_deg.len()),
    }
}

/// What the physics law is made of on this machine: the wound arc's springback and the
/// free span's share (docs/material.md).
fn physics_breakdown(m: &Material, t: &Tooling) {
    use wirebend::material::physics;
    let (d, r, span) = (t.wire_diameter, t.bend_radius, t.free_span());
    let (e, sy) = (m.youngs_modulus(), m.yield_stress());
    let Ok((gain, offset)) = physics::springback_law(d, r, span, e, sy) else {
        return;
    };
    let (lag, kept) = physics::free_span(d, r, span, e, sy);
    let ninety = 90f64.to_radians();
    println!(
        "  physics: the wound arc keeps {:.2} % of its angle; the {:.1} mm free span to the punch lags the wrap by {:.2}° and keeps {:.2}° itself: released = {gain:.4} × commanded − {:.2}°",
        gain * 100.0,
        span * 1e3,
        lag.to_degrees(),
        kept.to_degrees(),
        offset.to_degrees()
    );
    println!(
        "  a 90° bend needs {:.2}° (the wound arc alone would say {:.2}°)",
        ((ninety + offset) / gain).to_degrees(),
        (ninety / gain).to_degrees()
    );
}

fn show(m: &Material, args: &Args) -> Result<()> {
    println!("material: {} — {}", m.name, m.description);
    println!("source: {}", m.source);
    println!(
        "diameters {:.2}–{:.2} mm (nominal {:.2}); E {:.1} GPa, yield stress {:.0} MPa, density {:.0} kg/m³, outer-fibre strain ≤ {:.1} %",
        m.diameter_mm[0],
        m.diameter_mm[1],
        m.nominal_diameter_mm,
        m.youngs_modulus_gpa,
        m.yield_stress_mpa,
        m.density_kg_per_m3,
        m.max_strain * 100.0
    );
    let s = &m.springback;
    match (&s.both, &s.positive, &s.negative) {
        (Some(b), _, _) => println!("springback, both directions: {}", law_text(b)),
        (_, Some(p), Some(n)) => {
            println!("springback, counter-clockwise: {}", law_text(p));
            println!("springback, clockwise: {}", law_text(n));
        }
        _ => {}
    }
    let d = args.wire_diameter.unwrap_or(m.nominal_diameter_mm) * 1e-3;
    let machine = Machine::load(args.machine.as_deref())?;
    let t = Tooling::with_material(machine, Some(m.clone()), d)
        .with_context(|| format!("a {:.2} mm wire of {}", d * 1e3, m.name))?;
    println!(
        "on \"{}\" with a {:.2} mm wire (bend radius {:.3} mm):",
        t.machine.name,
        d * 1e3,
        t.bend_radius * 1e3
    );
    for released in [30.0f64, 60.0, 90.0, 120.0, 150.0] {
        let mut parts = Vec::new();
        for dir in Direction::BOTH {
            match t.springback.commanded(released.to_radians(), dir) {
                Ok(c) => parts.push(format!(
                    "{:.2}°{}",
                    c.commanded.to_degrees(),
                    if c.extrapolated {
                        " (extrapolated)"
                    } else {
                        ""
                    }
                )),
                Err(e) => parts.push(e),
            }
        }
        let both = if t.springback.symmetric() {
            parts[0].clone()
        } else {
            format!("{} counter-clockwise, {} clockwise", parts[0], parts[1])
        };
        println!("  {released:>5.0}° needs {both}");
    }
    let physics = [&s.both, &s.positive, &s.negative]
        .iter()
        .any(|l| matches!(l, Some(LawSpec::Physics {})));
    if physics {
        physics_breakdown(m, &t);
    }
    println!(
        "  smallest bend radius {:.2} mm; torque margin {:.1}× ({:.3} N·m needed, {:.1} N·m at the punch)",
        m.min_bend_radius(d) * 1e3,
        t.torque_margin().unwrap_or(f64::INFINITY),
        m.plastic_moment(d),
        t.machine.punch_torque()
    );
    Ok(())
}
