use super::{Units, finish};
use crate::{Error, Result};

#[derive(Clone, Copy, Debug, PartialEq)]
enum Separator {
    Comma,
    Semicolon,
    Whitespace,
}

impl Separator {
    /// Decided once per file from its first data row, so a stray comma later is an error
    /// rather than a silent reinterpretation.
    fn detect(line: &str) -> Self {
        if line.contains(';') {
            Separator::Semicolon
        } else if line.contains(',') {
            Separator::Comma
        } else {
            Separator::Whitespace
        }
    }

    fn split<'a>(self, line: &'a str, out: &mut Vec<&'a str>) {
        out.clear();
        match self {
            Separator::Comma => out.extend(line.split(',').map(str::trim)),
            Separator::Semicolon => out.extend(line.split(';').map(str::trim)),
            Separator::Whitespace => out.extend(line.split_ascii_whitespace()),
        }
    }
}

enum Field {
    Number(f64),
    NotANumber,
    NotFinite,
    Empty,
}

fn parse_field(field: &str, sep: Separator) -> Field {
    if field.is_empty() {
        return Field::Empty;
    }
    let parsed = if sep == Separator::Semicolon && field.contains(',') {
        // With `;` between fields, a comma is the decimal mark (European CSV).
        field.replace(',', ".").parse::<f64>()
    } else {
        field.parse::<f64>()
    };
    match parsed {
        Ok(v) if v.is_finite() => Field::Number(v),
        Ok(_) => Field::NotFinite,
        Err(_) => Field::NotANumber,
    }
}

/// Parses a delimited point list: 2 or 3 numeric columns separated by commas,
/// semicolons (decimal commas allowed) or whitespace; `#` starts a comment; the first
/// data row may be a header of non-numeric names.
pub(super) fn parse(text: &str, source: &str, units: Units) -> Result<super::Curve> {
    let mut rows: Vec<[f64; 3]> = Vec::new();
    let mut lines: Vec<usize> = Vec::new();
    let mut sep: Option<Separator> = None;
    let mut columns: Option<(usize, usize)> = None; // (count, line where it was set)
    let mut header_checked = false;
    let mut fields: Vec<&str> = Vec::with_capacity(4);
    let err = |line: usize, message: String| Error::Parse {
        file: source.to_string(),
        line,
        message,
    };

    for (index, raw) in text.lines().enumerate() {
        let line_no = index + 1;
        let content = match raw.find('#') {
            Some(i) => &raw[..i],
            None => raw,
        };
        let content = content.trim();
        if content.is_empty() {
            continue;
        }
        let sep = *sep.get_or_insert_with(|| Separator::detect(content));
        sep.split(content, &mut fields);

        let mut values = [0.0f64; 3];
        let mut bad: Option<(usize, &str, &'static str)> = None;
        let mut numeric = 0usize;
        for (k, f) in fields.iter().enumerate() {
            match parse_field(f, sep) {
                Field::Number(v) => {
                    if k < 3 {
                        values[k] = v;
                    }
                    numeric += 1;
                }
                Field::NotANumber => {
                    bad.get_or_insert((k, f, "is not a number"));
                }
                Field::NotFinite => {
                    bad.get_or_insert((k, f, "is not a finite number"));
                }
                Field::Empty => {
                    bad.get_or_insert((k, f, "is empty"));
                }
            }
        }
        if !header_checked {
            header_checked = true;
            if numeric == 0 && fields.iter().all(|f| !f.is_empty()) {
                continue; // a header row such as `x,y,z`
            }
        }
        if let Some((k, f, what)) = bad {
            let shown = if f.is_empty() {
                String::new()
            } else {
                format!(" \"{f}\"")
            };
            return Err(err(line_no, format!("field {}{shown} {what}", k + 1)));
        }
        match columns {
            None => {
                if !(2..=3).contains(&fields.len()) {
                    return Err(err(
                        line_no,
                        format!(
                            "row has {} fields; a point needs 2 (x y, planar) or 3 (x y z)",
                            fields.len()
                        ),
                    ));
                }
                columns = Some((fields.len(), line_no));
            }
            Some((count, first_line)) if count != fields.len() => {
                return Err(err(
                    line_no,
                    format!(
                        "row has {} fields, but the first data row (line {first_line}) has {count}",
                        fields.len()
                    ),
                ));
            }
            Some(_) => {}
        }
        rows.push(values);
        lines.push(line_no);
    }
    if rows.is_empty() {
        return Err(Error::Input {
            file: source.to_string(),
            message: "contains no points".into(),
        });
    }
    let planar = columns.is_some_and(|(c, _)| c == 2);
    finish(rows, lines, source, units, planar)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ok(text: &str) -> super::super::Curve {
        parse(text, "t.csv", Units::Mm).unwrap()
    }
    fn fail(text: &str) -> String {
        parse(text, "t.csv", Units::Mm).unwrap_err().to_string()
    }

    #[test]
    fn separators_headers_and_comments() {
        let c = ok("# a comment\nx,y,z\n0,0,0\n10, 0 ,0 # trailing\n\n10,10,5\n");
        assert_eq!(c.points.len(), 3);
        assert_eq!(c.lines, vec![3, 4, 6]);
        assert!((c.points[2].z - 0.005).abs() < 1e-15);

        let c = ok("0 0 0\n1\t2   3\n");
        assert!((c.points[1].y - 0.002).abs() < 1e-15);

        let c = ok("x;y;z\n0,5;1,25;0\n2;3;4\n");
        assert!((c.points[0].x - 0.0005).abs() < 1e-15);
        assert!((c.points[0].y - 0.00125).abs() < 1e-15);
    }

    #[test]
    fn two_columns_are_planar() {
        let c = ok("0,0\n50,0\n50,50\n");
        assert!(c.planar);
        assert!(c.points.iter().all(|p| p.z == 0.0));
    }

    #[test]
    fn duplicates_are_counted() {
        let c = ok("0,0,0\n0,0,0\n1,0,0\n1,0,0\n1,0,0\n2,0,0\n");
        assert_eq!(c.points.len(), 3);
        assert_eq!(c.duplicates_removed, 3);
    }

    #[test]
    fn bad_inputs_name_the_line() {
        assert_eq!(
            fail("0,0,0\n1,abc,0\n"),
            "t.csv:2: field 2 \"abc\" is not a number"
        );
        assert_eq!(
            fail("0,0,0\n1,nan,0\n"),
            "t.csv:2: field 2 \"nan\" is not a finite number"
        );
        assert_eq!(
            fail("0,0,0\n1,inf,0\n"),
            "t.csv:2: field 2 \"inf\" is not a finite number"
        );
        assert_eq!(
            fail("0,0,0\n1,0\n"),
            "t.csv:2: row has 2 fields, but the first data row (line 1) has 3"
        );
        assert_eq!(fail("0,0,0,\n"), "t.csv:1: field 4 is empty");
        assert!(fail("1,2,3,4\n").contains("row has 4 fields"));
        assert!(fail("5,5,5\n5,5,5\n").contains("has 1 distinct point"));
        assert!(fail("# nothing\n").contains("contains no points"));
        // A header-like row after data is an error, not skipped.
        assert!(fail("0,0,0\nx,y,z\n").starts_with("t.csv:2: field 1 \"x\""));
    }
}
