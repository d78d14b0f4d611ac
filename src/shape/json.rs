use super::{Units, finish};
use crate::{Error, Result};
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CurveJson {
    units: Option<String>,
    points: Vec<Vec<f64>>,
}

/// Parses `{"units": "mm", "points": [[x, y, z], ...]}` (or `[x, y]` for planar curves).
/// The file's own units win; a conflicting `--units` is an error, not a guess.
pub(super) fn parse(text: &str, source: &str, cli_units: Option<Units>) -> Result<super::Curve> {
    let doc: CurveJson = serde_json::from_str(text).map_err(|e| Error::Parse {
        file: source.to_string(),
        line: e.line(),
        message: format!("invalid curve JSON: {e}"),
    })?;
    let file_units = match &doc.units {
        Some(u) => Some(u.parse::<Units>().map_err(|m| Error::Input {
            file: source.to_string(),
            message: format!("\"units\": {m}"),
        })?),
        None => None,
    };
    let units = match (file_units, cli_units) {
        (Some(f), Some(c)) if f != c => {
            return Err(Error::Input {
                file: source.to_string(),
                message: format!(
                    "the file says its units are {f} but {c} were asked for; drop one of them"
                ),
            });
        }
        (Some(f), _) => f,
        (None, c) => c.unwrap_or_default(),
    };
    let mut rows = Vec::with_capacity(doc.points.len());
    let mut lines = Vec::with_capacity(doc.points.len());
    let mut width = None;
    for (i, p) in doc.points.iter().enumerate() {
        let bad = |m: String| Error::Input {
            file: source.to_string(),
            message: format!("point {} (index {i}): {m}", i + 1),
        };
        if !(2..=3).contains(&p.len()) {
            return Err(bad(format!(
                "has {} coordinates; a point needs 2 or 3",
                p.len()
            )));
        }
        match width {
            None => width = Some(p.len()),
            Some(w) if w != p.len() => {
                return Err(bad(format!(
                    "has {} coordinates but point 1 has {w}",
                    p.len()
                )));
            }
            Some(_) => {}
        }
        rows.push([p[0], p[1], p.get(2).copied().unwrap_or(0.0)]);
        lines.push(i + 1);
    }
    if rows.is_empty() {
        return Err(Error::Input {
            file: source.to_string(),
            message: "contains no points".into(),
        });
    }
    finish(rows, lines, source, units, width == Some(2))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_units_and_points() {
        let c = parse(
            r#"{"units":"m","points":[[0,0,0],[1,0,0]]}"#,
            "c.json",
            None,
        )
        .unwrap();
        assert_eq!(c.points[1].x, 1.0);
        let c = parse(r#"{"points":[[0,0],[3,4]]}"#, "c.json", Some(Units::In)).unwrap();
        assert!((c.length() - 5.0 * 0.0254).abs() < 1e-15);
        assert!(c.planar);
    }

    #[test]
    fn errors_are_specific() {
        let e = parse(r#"{"units":"mm","points":[[0,0,0],[1,0]]}"#, "c.json", None)
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "c.json: point 2 (index 1): has 2 coordinates but point 1 has 3"
        );
        let e = parse(
            r#"{"units":"mm","points":[[0,0,0]]}"#,
            "c.json",
            Some(Units::M),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("but m were asked for"), "{e}");
        let e = parse("{\"points\": [[0,0,0],\n [1,\"a\",0]]}", "c.json", None)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.json:2: invalid curve JSON"), "{e}");
        let e = parse(r#"{"units":"ft","points":[]}"#, "c.json", None)
            .unwrap_err()
            .to_string();
        assert!(e.contains("unknown unit \"ft\""));
    }
}
