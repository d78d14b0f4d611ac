//! ASCII PLY point clouds (what depth-camera tools export): the `vertex` element's x,
//! y, z properties; other elements and properties are skipped. Binary PLY is refused
//! with a message saying how to export ASCII.

use super::Units;
use crate::geom::Vec3;
use crate::{Error, Result};

/// Vertices of an ASCII PLY file, scaled from `units` to metres.
pub fn parse(text: &str, source: &str, units: Units) -> Result<Vec<Vec3>> {
    let bad = |line: usize, message: String| Error::Parse {
        file: source.to_string(),
        line,
        message,
    };
    let mut lines = text.lines().enumerate();
    match lines.next() {
        Some((_, l)) if l.trim() == "ply" => {}
        _ => {
            return Err(bad(
                1,
                "not a PLY file (the first line must be \"ply\")".into(),
            ));
        }
    }
    // (element name, count, property names) in file order.
    let mut elements: Vec<(String, usize, Vec<String>)> = Vec::new();
    let mut body_start = None;
    for (k, l) in lines.by_ref() {
        let words: Vec<&str> = l.split_whitespace().collect();
        match words.as_slice() {
            ["format", f, ..] if *f != "ascii" => {
                return Err(bad(
                    k + 1,
                    format!("{f} PLY is not read: export the point cloud as ASCII PLY"),
                ));
            }
            ["element", name, count] => {
                let n: usize = count.parse().map_err(|_| {
                    bad(k + 1, format!("element count \"{count}\" is not a number"))
                })?;
                elements.push((name.to_string(), n, Vec::new()));
            }
            ["property", "list", ..] => {
                if let Some(e) = elements.last_mut() {
                    e.2.push("list".into());
                }
            }
            ["property", _, name] => {
                if let Some(e) = elements.last_mut() {
                    e.2.push(name.to_string());
                }
            }
            ["end_header"] => {
                body_start = Some(k + 1);
                break;
            }
            _ => {}
        }
    }
    let Some(mut line_no) = body_start else {
        return Err(bad(1, "the header has no end_header".into()));
    };
    let scale = units.to_metres();
    let mut points = Vec::new();
    for (name, count, props) in &elements {
        let pos = |p: &str| props.iter().position(|n| n == p);
        let xyz = (pos("x"), pos("y"), pos("z"));
        for _ in 0..*count {
            let Some((k, l)) = lines.next() else {
                return Err(bad(
                    line_no + 1,
                    format!("the file ends inside element \"{name}\""),
                ));
            };
            line_no = k + 1;
            if name != "vertex" {
                continue;
            }
            let (Some(ix), Some(iy), Some(iz)) = xyz else {
                return Err(bad(line_no, "the vertex element has no x, y and z".into()));
            };
            let words: Vec<&str> = l.split_whitespace().collect();
            let get = |i: usize| -> Result<f64> {
                let w = words.get(i).copied().unwrap_or("");
                let v: f64 = w.parse().map_err(|_| {
                    bad(
                        line_no,
                        format!(
                            "\"{}\" is not a number",
                            w.chars().take(40).collect::<String>()
                        ),
                    )
                })?;
                if v.is_finite() {
                    Ok(v)
                } else {
                    Err(bad(line_no, format!("{v} is not a finite coordinate")))
                }
            };
            points.push(Vec3::new(get(ix)?, get(iy)?, get(iz)?) * scale);
        }
    }
    if points.is_empty() {
        return Err(Error::Input {
            file: source.into(),
            message: "has no vertices".into(),
        });
    }
    Ok(points)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_vertices_and_skips_the_rest() {
        let text = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\nproperty uchar red\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n1 2 3 255\n4 5 6 0\n3 0 1 1\n";
        let p = parse(text, "a.ply", Units::Mm).unwrap();
        assert_eq!(p.len(), 2);
        assert!((p[1] - Vec3::new(4e-3, 5e-3, 6e-3)).length() < 1e-15);
        let e = parse(
            &text.replace("ascii", "binary_little_endian"),
            "b.ply",
            Units::Mm,
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("export the point cloud as ASCII PLY"), "{e}");
        let e = parse(&text.replace("4 5 6 0", "4 x 6 0"), "c.ply", Units::Mm)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("c.ply:12:"), "{e}");
    }
}
