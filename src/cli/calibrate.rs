use super::common::write_file;
use anyhow::Result;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::material::calibration::{Refit, read_measurements, refit};
use wirebend::material::{DEFAULT_MATERIAL, Direction, Material};

#[derive(clap::Args)]
pub struct Args {
    /// Measured bends: CSV with a header `commanded_deg,released_deg,direction`
    /// (optional `diameter_mm`, `batch`), degrees (docs/calibration.md).
    pub measurements: PathBuf,
    /// The material to start from (bundled name or TOML file): its properties are kept,
    /// its springback law replaced. Default: the 1.6 mm galvanised steel.
    #[arg(long, value_name = "NAME|FILE")]
    pub material: Option<String>,
    /// Where to write the calibrated material (TOML).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also draw the points and the fitted laws (SVG).
    #[arg(long)]
    pub svg: Option<PathBuf>,
}

pub fn run(args: Args) -> Result<ExitCode> {
    let mut material = Material::resolve(args.material.as_deref().unwrap_or(DEFAULT_MATERIAL))?;
    let text = wirebend::error::read_text(&args.measurements)?;
    let source = args.measurements.display().to_string();
    let rows = read_measurements(&text, &source)?;
    for (k, (_, d)) in rows.iter().enumerate() {
        if let Some(d) = d
            && !material.fits(d * 1e-3)
        {
            anyhow::bail!(
                "{source}: measured bend {} is of a {d} mm wire, but \"{}\" is for {:.2}–{:.2} mm",
                k + 1,
                material.name,
                material.diameter_mm[0],
                material.diameter_mm[1]
            );
        }
    }
    let part = material
        .measurements
        .iter()
        .map(|m| m.part + 1)
        .max()
        .unwrap_or(0);
    let first = material.measurements.len();
    material.measurements.extend(
        rows.into_iter()
            .map(|(m, _)| wirebend::material::Measurement { part, ..m }),
    );
    let report = refit(&mut material)?;
    if !material.name.ends_with("-calibrated") {
        material.name = format!("{}-calibrated", material.name);
    }
    material.source = format!(
        "{} Springback calibrated from {} ({} measured bends).",
        material.source,
        source,
        material.measurements.len() - first
    );
    print_report(&material, &report, first);
    write_file(&args.output, &material.to_toml())?;
    println!(
        "wrote {} (use it with --material {})",
        args.output.display(),
        args.output.display()
    );
    if let Some(svg) = &args.svg {
        write_file(svg, &plot(&material, &report))?;
        println!("wrote {}", svg.display());
    }
    Ok(ExitCode::SUCCESS)
}

pub fn print_report(material: &Material, report: &Refit, first_new: usize) {
    for note in &report.notes {
        println!("note: {note}");
    }
    let names = ["both directions", "clockwise (wire flipped)"];
    for (k, f) in report.fits.iter().enumerate() {
        let Some((fit, idx)) = f else { continue };
        let label = if report.fits[1].is_some() {
            if k == 0 {
                "counter-clockwise"
            } else {
                names[1]
            }
        } else {
            names[0]
        };
        println!(
            "{label}: released = {:.5} × commanded − {:.3}° (residual σ {:.3}°, 95 % within {:.3}–{:.3}°, {} bends){}",
            fit.gain,
            fit.offset_deg,
            fit.sigma_deg,
            fit.sigma_interval.0,
            fit.sigma_interval.1,
            idx.len(),
            if fit.table.is_some() {
                "; written as a monotone table of the median at each angle"
            } else {
                "; written as this linear law"
            }
        );
        println!(
            "  a 90° bend is commanded as {:.3}°",
            (90.0 + fit.offset_deg) / fit.gain
        );
        let worst = (0..idx.len())
            .filter(|j| !fit.outliers.contains(j))
            .map(|j| fit.residuals[j].abs())
            .fold(0.0, f64::max);
        let new = idx.iter().filter(|&&i| i >= first_new).count();
        println!(
            "  {} of its bends new, largest trusted residual {worst:.3}°, {} distrusted",
            new,
            fit.outliers.len()
        );
        for (j, &i) in idx.iter().enumerate() {
            let m = &material.measurements[i];
            let distrusted = fit.outliers.contains(&j);
            if distrusted {
                println!(
                    "  {} {:>8.3}° → {:>8.3}°, residual {:+.3}°{}",
                    if distrusted { "!" } else { " " },
                    m.commanded_deg,
                    m.released_deg,
                    fit.residuals[j],
                    if distrusted {
                        "  distrusted (more than 4 robust σ and 0.5° off): not used"
                    } else {
                        ""
                    }
                );
            }
        }
    }
    println!(
        "angle uncertainty for the predicted error envelope: {:.3}° (1σ, the upper 95 % bound of the residual spread)",
        material.angle_sigma_deg
    );
}

/// Measured points (trusted filled, distrusted hollow) and each direction's law, released
/// minus commanded against commanded, so the springback itself is visible.
fn plot(material: &Material, report: &Refit) -> String {
    let (w, h, pad) = (760.0, 440.0, 60.0);
    let ms = &material.measurements;
    let xmin = ms
        .iter()
        .map(|m| m.commanded_deg)
        .fold(f64::INFINITY, f64::min)
        - 5.0;
    let xmax = ms
        .iter()
        .map(|m| m.commanded_deg)
        .fold(f64::NEG_INFINITY, f64::max)
        + 5.0;
    let d = |m: &wirebend::material::Measurement| m.released_deg - m.commanded_deg;
    let ymin = ms.iter().map(d).fold(f64::INFINITY, f64::min) - 1.0;
    let ymax = ms.iter().map(d).fold(f64::NEG_INFINITY, f64::max) + 1.0;
    let px = |x: f64| pad + (x - xmin) / (xmax - xmin) * (w - 2.0 * pad);
    let py = |y: f64| h - pad - (y - ymin) / (ymax - ymin) * (h - 2.0 * pad);
    let mut s = String::new();
    let _ = write!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" font-family="sans-serif" font-size="12">
<rect width="100%" height="100%" fill="white"/>
<text x="{pad}" y="22" font-size="14">{}</text>
<text x="{pad}" y="40" font-size="12">springback (released − commanded) against the commanded angle; lines: the fitted law</text>
<line x1="{pad}" y1="{}" x2="{}" y2="{}" stroke="black"/><line x1="{pad}" y1="{pad}" x2="{pad}" y2="{}" stroke="black"/>
<text x="{}" y="{}" text-anchor="middle">commanded angle (°)</text>
<text x="16" y="{}" transform="rotate(-90 16 {})" text-anchor="middle">released − commanded (°)</text>
"#,
        material.name,
        h - pad,
        w - pad,
        h - pad,
        h - pad,
        w / 2.0,
        h - 18.0,
        h / 2.0,
        h / 2.0
    );
    let step = if xmax - xmin > 100.0 { 30.0 } else { 10.0 };
    let mut x = (xmin / step).ceil() * step;
    while x <= xmax {
        let _ = write!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">{x:.0}</text>"#,
            px(x),
            h - pad + 16.0
        );
        x += step;
    }
    let ystep = ((ymax - ymin) / 6.0).max(0.5).ceil();
    let mut y = (ymin / ystep).ceil() * ystep;
    while y <= ymax {
        let _ = write!(
            s,
            r##"<text x="{:.1}" y="{:.1}" text-anchor="end">{y:.0}</text><line x1="{pad}" x2="{:.1}" y1="{:.1}" y2="{:.1}" stroke="#eee"/>"##,
            pad - 6.0,
            py(y) + 4.0,
            w - pad,
            py(y),
            py(y)
        );
        y += ystep;
    }
    let colours = ["#1f77b4", "#d62728"];
    for (k, f) in report.fits.iter().enumerate() {
        let Some((fit, idx)) = f else { continue };
        let c = colours[k];
        let line: Vec<String> = (0..=40)
            .map(|i| {
                let x = xmin + (xmax - xmin) * i as f64 / 40.0;
                format!("{:.1},{:.1}", px(x), py(fit.released(x) - x))
            })
            .collect();
        let _ = write!(
            s,
            r#"<polyline points="{}" fill="none" stroke="{c}" stroke-width="2"/>"#,
            line.join(" ")
        );
        for (j, &i) in idx.iter().enumerate() {
            let m = &ms[i];
            let fill = if fit.outliers.contains(&j) { "none" } else { c };
            let _ = write!(
                s,
                r#"<circle cx="{:.1}" cy="{:.1}" r="4" fill="{fill}" stroke="{c}"/>"#,
                px(m.commanded_deg),
                py(d(m))
            );
        }
    }
    let label = |k: usize| match (k, report.fits[1].is_some()) {
        (0, false) => "both directions".to_string(),
        (k, _) => Direction::BOTH[k].to_string(),
    };
    for (k, colour) in colours.iter().enumerate() {
        if report.fits[k].is_some() {
            let _ = write!(
                s,
                r#"<text x="{:.1}" y="{:.1}" fill="{}">● {} (hollow: distrusted)</text>"#,
                w - pad - 260.0,
                pad + 16.0 * k as f64,
                colour,
                label(k)
            );
        }
    }
    s.push_str("</svg>\n");
    s
}
