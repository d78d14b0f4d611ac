use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use wirebend::bend::{BendParams, FromCurve, bend_set_from_curve};
use wirebend::machine::{self, defaults};
use wirebend::shape::{Curve, Units, read_curve};

/// Chord error of sampled shapes whose deviation from a curve is printed (m): deviations
/// are exact to this much.
pub const SHAPE_CHORD_ERROR: f64 = 1e-6;

/// Options shared by every command that turns a curve into bends.
#[derive(clap::Args, Clone, Debug)]
pub struct CurveArgs {
    /// Desired curve: CSV/TXT/XYZ point list or JSON {"units","points"}.
    pub curve: PathBuf,
    /// Units of a text point file (JSON files say their own).
    #[arg(long, value_parser = parse_units)]
    pub units: Option<Units>,
    /// RDP simplification tolerance (mm).
    #[arg(long, default_value_t = 1.0)]
    pub tolerance: f64,
    /// Wire diameter (mm).
    #[arg(long, default_value_t = 1.6)]
    pub wire_diameter: f64,
    /// Straight stock kept at the held end for the gripper (mm).
    #[arg(long, default_value_t = 100.0)]
    pub grip_allowance: f64,
    /// Merge two bends whose straight is too short for both setbacks, instead of failing.
    #[arg(long)]
    pub merge_short: bool,
}

fn parse_units(s: &str) -> std::result::Result<Units, String> {
    s.parse()
}

impl CurveArgs {
    pub fn params(&self) -> Result<BendParams> {
        let d = self.wire_diameter * 1e-3;
        if !(d.is_finite() && d > 0.0) {
            anyhow::bail!("--wire-diameter must be a positive number of mm");
        }
        if !(self.grip_allowance.is_finite() && self.grip_allowance >= 0.0) {
            anyhow::bail!("--grip-allowance must be zero or a positive number of mm");
        }
        Ok(BendParams {
            wire_diameter: d,
            bend_radius: machine::bend_radius(defaults::CENTRE_ROLLER_RADIUS, d),
            grip_allowance: self.grip_allowance * 1e-3,
            min_flange: machine::min_flange(
                defaults::CENTRE_ROLLER_RADIUS,
                defaults::SIDE_ROLLER_RADIUS,
                defaults::ROLLER_DISTANCE,
                d,
            ),
            merge_short: self.merge_short,
        })
    }

    pub fn read(&self) -> Result<Curve> {
        Ok(read_curve(&self.curve, self.units)?)
    }

    /// Reads, simplifies and converts the curve, printing what was done to it.
    pub fn bend_set(&self) -> Result<(Curve, FromCurve, BendParams)> {
        let curve = self.read()?;
        let params = self.params()?;
        print_curve(&curve, &self.curve);
        let fc = bend_set_from_curve(&curve, self.tolerance * 1e-3, &params)
            .with_context(|| format!("cannot make a bend set of {}", self.curve.display()))?;
        println!(
            "simplified: {} vertices (RDP tolerance {:.3} mm), max deviation {:.4} mm",
            fc.simplified.indices.len(),
            self.tolerance,
            fc.simplified.max_deviation * 1e3
        );
        if fc.built.straight_vertices > 0 {
            println!(
                "note: {} vertices lie on a straight line and are not bends",
                fc.built.straight_vertices
            );
        }
        for m in &fc.built.merges {
            println!(
                "merged: bends {} and {} (straight {:.3} mm < {:.3} mm needed) into one vertex, moved up to {:.3} mm",
                m.first + 1,
                m.second + 1,
                m.available * 1e3,
                m.needed * 1e3,
                m.moved * 1e3
            );
        }
        Ok((curve, fc, params))
    }
}

pub fn print_curve(curve: &Curve, path: &Path) {
    println!(
        "curve: {} — {} points ({}{}), length {:.3} mm",
        path.display(),
        curve.points.len(),
        curve.units,
        if curve.planar { ", planar" } else { "" },
        curve.length() * 1e3
    );
    if curve.duplicates_removed > 0 {
        println!(
            "note: removed {} consecutive duplicate point{}",
            curve.duplicates_removed,
            if curve.duplicates_removed == 1 {
                ""
            } else {
                "s"
            }
        );
    }
}

pub fn write_file(path: &Path, text: &str) -> Result<()> {
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// A plan.json, parsed and version-checked; errors name the file (and line).
pub fn read_plan(path: &Path) -> Result<wirebend::plan::document::Plan> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(wirebend::plan::verify::parse(
        &text,
        &path.display().to_string(),
    )?)
}
