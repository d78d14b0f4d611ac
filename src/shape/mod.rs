//! Reading desired curves: text point lists (CSV, TXT, XYZ) and JSON, with units and
//! validation. Every problem names the file and line; nothing is silently fixed.

mod json;
pub mod ply;
pub mod smooth;
mod text;
mod units;

pub use units::Units;

use crate::geom::Vec3;
use crate::{Error, Result};
use std::path::Path;

/// Consecutive points closer than this (m) are one point.
pub const DUPLICATE_DISTANCE: f64 = 1e-9;

/// A desired curve as dense points in metres, in the order the file lists them.
#[derive(Clone, Debug)]
pub struct Curve {
    pub points: Vec<Vec3>,
    /// 1-based source line (or JSON point index + 1) of each point.
    pub lines: Vec<usize>,
    /// File name used in messages.
    pub source: String,
    pub units: Units,
    /// Consecutive duplicates that were dropped (reported to the user).
    pub duplicates_removed: usize,
    /// True when the file had two columns (a planar curve, z = 0).
    pub planar: bool,
}

impl Curve {
    pub fn length(&self) -> f64 {
        crate::geom::polyline_length(&self.points)
    }
}

/// Reads a curve file; `.json` is JSON, anything else a delimited text point list.
/// A file that names its units (JSON's `units`, a text header's `x_in` or `x [m]`)
/// is read in them; `units` must then agree. Otherwise `units`, or mm.
pub fn read_curve(path: &Path, units: Option<Units>) -> Result<Curve> {
    let source = path.display().to_string();
    let text = crate::error::read_text(path)?;
    let is_json = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"));
    if is_json {
        json::parse(&text, &source, units)
    } else {
        text::parse(&text, &source, units)
    }
}

/// A curve from its text: JSON (`{"units","points"}`) when `json`, else a point list;
/// the same checks as [`read_curve`], errors naming `source` and the line.
pub fn parse_curve(text: &str, source: &str, units: Option<Units>, json: bool) -> Result<Curve> {
    if json {
        json::parse(text, source, units)
    } else {
        text::parse(text, source, units)
    }
}

/// A point cloud or point list: ASCII PLY (`.ply`), or any curve file (CSV/TXT/XYZ,
/// JSON), in `units` (default mm) → metres.
pub fn read_points(path: &Path, units: Option<Units>) -> Result<Vec<Vec3>> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("ply"))
    {
        let text = crate::error::read_text(path)?;
        return ply::parse(
            &text,
            &path.display().to_string(),
            units.unwrap_or_default(),
        );
    }
    Ok(read_curve(path, units)?.points)
}

/// Largest coordinate of a curve point (m): a reader's sanity bound (the bend set
/// bounds the wire itself, `bend::MAX_STOCK`).
pub const MAX_COORDINATE: f64 = 1000.0;
/// Longest curve (m of wire).
pub const MAX_LENGTH: f64 = 10_000.0;

/// Scales raw rows to metres, drops consecutive duplicates (in place) and checks that a
/// curve remains.
fn finish(
    raw: Vec<[f64; 3]>,
    mut lines: Vec<usize>,
    source: &str,
    units: Units,
    planar: bool,
) -> Result<Curve> {
    let scale = units.to_metres();
    let mut points: Vec<Vec3> = raw
        .into_iter()
        .map(|r| Vec3::from_array(r) * scale)
        .collect();
    let mut kept = 0usize;
    for i in 0..points.len() {
        if kept > 0 && points[kept - 1].distance(points[i]) < DUPLICATE_DISTANCE {
            continue;
        }
        points[kept] = points[i];
        lines[kept] = lines[i];
        kept += 1;
    }
    let duplicates_removed = points.len() - kept;
    points.truncate(kept);
    lines.truncate(kept);
    // A wire part spans metres at most; coordinates beyond this are a units mistake or
    // garbage, and would overflow lengths (1e308 mm gives an infinite length).
    if let Some((i, p)) = points
        .iter()
        .enumerate()
        .find(|(_, p)| p.abs().max_element() > MAX_COORDINATE)
    {
        return Err(Error::Parse {
            file: source.to_string(),
            line: lines[i],
            message: format!(
                "a coordinate of {:.3e} m is beyond the ±{MAX_COORDINATE} m a bending cell can hold (check the units: {units})",
                p.abs().max_element()
            ),
        });
    }
    let length: f64 = points.windows(2).map(|w| w[0].distance(w[1])).sum();
    if length > MAX_LENGTH {
        return Err(Error::Input {
            file: source.to_string(),
            message: format!(
                "the curve is {length:.1} m long; wirebend bends parts up to {MAX_LENGTH} m of wire (check the units: {units})"
            ),
        });
    }
    if points.len() < 2 {
        return Err(Error::Input {
            file: source.to_string(),
            message: format!(
                "has {} distinct point{}; a curve needs at least two (its length would be zero)",
                points.len(),
                if points.len() == 1 { "" } else { "s" }
            ),
        });
    }
    Ok(Curve {
        points,
        lines,
        source: source.to_string(),
        units,
        duplicates_removed,
        planar,
    })
}
