use super::BendSet;
use std::fmt::Write;

/// One row of an LRA (length, rotation, angle) bend table, in mm and degrees.
/// The last row has no bend: it is the free end's straight.
#[derive(Clone, Debug, PartialEq)]
pub struct LraRow {
    /// 1-based bend number; `None` for the free end.
    pub bend: Option<usize>,
    /// Straight feed before this bend (mm): from the held end for bend 1.
    pub feed_mm: f64,
    /// Rotation relative to the previous bend's plane (deg).
    pub rotation_deg: f64,
    /// Rotation from the first bend's plane (deg).
    pub cumulative_deg: f64,
    pub angle_deg: f64,
    /// Centreline radius of the released arc (mm): larger than the roller's by the
    /// springback.
    pub clr_mm: f64,
    /// The angle the machine winds to leave `angle_deg` after springback (deg).
    pub commanded_deg: f64,
    pub lift_deg: f64,
    /// Arc length from the held end to the bend's start (mm).
    pub s_mm: f64,
}

pub fn lra_rows(set: &BendSet) -> Vec<LraRow> {
    let cumulative = set.cumulative_rotations();
    let mut rows: Vec<LraRow> = set
        .bends
        .iter()
        .enumerate()
        .map(|(i, b)| LraRow {
            bend: Some(i + 1),
            feed_mm: set.straight_before(i) * 1e3,
            rotation_deg: b.rotation.to_degrees(),
            cumulative_deg: cumulative[i].to_degrees(),
            angle_deg: b.angle.to_degrees(),
            clr_mm: set.released_radius(i) * 1e3,
            commanded_deg: b.commanded.to_degrees(),
            lift_deg: b.lift.to_degrees(),
            s_mm: b.s * 1e3,
        })
        .collect();
    let end_s = set
        .bends
        .len()
        .checked_sub(1)
        .map_or(0.0, |i| set.arc_end(i));
    rows.push(LraRow {
        bend: None,
        feed_mm: set.free_end_length() * 1e3,
        rotation_deg: 0.0,
        cumulative_deg: 0.0,
        angle_deg: 0.0,
        clr_mm: 0.0,
        commanded_deg: 0.0,
        lift_deg: 0.0,
        s_mm: end_s * 1e3,
    });
    rows
}

/// CSV: `bend,L_mm,R_deg,R_cumulative_deg,A_deg,CLR_mm,lift_deg,s_mm,A_commanded_deg`;
/// the last row (`end`) is the free straight and leaves the bend columns empty.
pub fn lra_csv(set: &BendSet) -> String {
    lra_csv_of(&lra_rows(set), None)
}

/// The CSV of `rows`, with a last column `direction` when `directions` gives each
/// bend's (by bend number − 1; `None` for a bend not made).
pub fn lra_csv_of(rows: &[LraRow], directions: Option<&[Option<&str>]>) -> String {
    let mut out =
        String::from("bend,L_mm,R_deg,R_cumulative_deg,A_deg,CLR_mm,lift_deg,s_mm,A_commanded_deg");
    out += if directions.is_some() {
        ",direction\n"
    } else {
        "\n"
    };
    for r in rows {
        match r.bend {
            Some(n) => write!(
                out,
                "{n},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4},{:.4}",
                r.feed_mm,
                r.rotation_deg,
                r.cumulative_deg,
                r.angle_deg,
                r.clr_mm,
                r.lift_deg,
                r.s_mm,
                r.commanded_deg
            ),
            None => write!(out, "end,{:.4},,,,,,{:.4},", r.feed_mm, r.s_mm),
        }
        .expect("writing to a String cannot fail");
        if let Some(d) = directions {
            let made = r.bend.and_then(|n| d.get(n - 1).copied().flatten());
            out.push(',');
            out.push_str(made.unwrap_or(""));
        }
        out.push('\n');
    }
    out
}

/// The bend table for a terminal.
pub fn lra_table(set: &BendSet) -> String {
    let mut out = String::new();
    writeln!(
        out,
        "{:>4}  {:>9}  {:>9}  {:>9}  {:>8}  {:>7}  {:>7}  {:>9}  {:>9}",
        "bend", "L [mm]", "R [deg]", "ΣR [deg]", "A [deg]", "CLR", "lift", "s [mm]", "A cmd"
    )
    .unwrap();
    for r in lra_rows(set) {
        match r.bend {
            Some(n) => writeln!(
                out,
                "{n:>4}  {:>9.3}  {:>9.3}  {:>9.3}  {:>8.3}  {:>7.2}  {:>7.2}  {:>9.3}  {:>9.3}",
                r.feed_mm,
                r.rotation_deg,
                r.cumulative_deg,
                r.angle_deg,
                r.clr_mm,
                r.lift_deg,
                r.s_mm,
                r.commanded_deg
            ),
            None => writeln!(
                out,
                "{:>4}  {:>9.3}  {:>9}  {:>9}  {:>8}  {:>7}  {:>7}  {:>9.3}",
                "end", r.feed_mm, "", "", "", "", "", r.s_mm
            ),
        }
        .unwrap();
    }
    out
}
