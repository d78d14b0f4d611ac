//! The `bendset` command as a user runs it: output on good input, exit code 1 and a
//! message naming file and line on bad input.
mod common;
use common::{stderr, stdout, temp_file, wirebend};

#[test]
fn square_prints_three_right_angle_bends() {
    let out = wirebend(&["bendset", "examples/square.csv", "--material", "none"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(text.contains("3 bends:"), "{text}");
    assert!(text.contains("material: none"), "{text}");
    let bend_rows: Vec<&str> = text
        .lines()
        .filter(|l| l.trim_start().starts_with(['1', '2', '3']) && l.contains("90.000"))
        .collect();
    assert_eq!(bend_rows.len(), 3, "{text}");
    // The rounded corners sit R·(sec 45° − 1) = 4.4735 mm inside the sharp ones.
    assert!(
        text.contains("final shape vs input: max 4.4735 mm"),
        "{text}"
    );
    // The default material (1.6 mm galvanised steel, physics law with its free span):
    // a 90° bend is commanded as 95.475°, and the released arc's radius
    // 10.8·95.475/90 = 11.457 mm rounds the corner by 11.457·(sec 45° − 1) = 4.746 mm.
    let out = wirebend(&["bendset", "examples/square.csv"]);
    let text = stdout(&out);
    assert!(text.contains("material: galvanised-steel-1.6"), "{text}");
    assert!(
        text.contains("90.000    11.46     0.00    138.543     95.475"),
        "{text}"
    );
    assert!(
        text.contains("final shape vs input: max 4.7456 mm"),
        "{text}"
    );
}

#[test]
fn every_bundled_example_makes_a_bend_set() {
    for ex in [
        "square.csv",
        "pentagon.csv",
        "polygon3d.csv",
        "helix.xyz",
        "arch.json",
    ] {
        let path = format!("examples/{ex}");
        let out = wirebend(&["bendset", &path]);
        assert!(out.status.success(), "{ex}: {}", stderr(&out));
    }
}

#[test]
fn json_and_csv_outputs_are_written() {
    let json = temp_file("out.json", "");
    let csv = temp_file("out.csv", "");
    let out = wirebend(&[
        "bendset",
        "examples/polygon3d.csv",
        "--json",
        json.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let set: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(set["format"], 2);
    assert!(
        set["bends"][0]["commanded"].as_f64().unwrap() > set["bends"][0]["angle"].as_f64().unwrap()
    );
    assert_eq!(set["bends"].as_array().unwrap().len(), 5);
    let table = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(table.lines().count(), 7);
    assert!(
        table
            .lines()
            .nth(2)
            .unwrap()
            .starts_with("2,27.0860,90.0000,")
    );
}

fn fails_with(name: &str, text: &str, extra: &[&str], message: &str) {
    let path = temp_file(name, text);
    let mut args = vec!["bendset", path.to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = wirebend(&args);
    assert_eq!(out.status.code(), Some(1), "{name}: {}", stdout(&out));
    let err = stderr(&out);
    assert!(
        err.contains(message),
        "{name}: expected {message:?} in {err:?}"
    );
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn bad_inputs_exit_1_with_a_specific_message() {
    fails_with(
        "text.csv",
        "0,0,0\n1,x,0\n",
        &[],
        "text.csv:2: field 2 \"x\" is not a number",
    );
    fails_with(
        "nan.csv",
        "0,0,0\n1,NaN,0\n",
        &[],
        "nan.csv:2: field 2 \"NaN\" is not a finite number",
    );
    fails_with(
        "inf.csv",
        "0 0 0\n1 0 inf\n",
        &[],
        "inf.csv:2: field 3 \"inf\" is not a finite number",
    );
    fails_with(
        "ragged.csv",
        "x,y,z\n0,0,0\n1,0\n",
        &[],
        "ragged.csv:3: row has 2 fields, but the first data row (line 2) has 3",
    );
    fails_with(
        "one.csv",
        "5,5,5\n5,5,5\n",
        &[],
        "one.csv: has 1 distinct point; a curve needs at least two",
    );
    fails_with(
        "empty.csv",
        "# nothing here\n",
        &[],
        "empty.csv: contains no points",
    );
    fails_with(
        "units.csv",
        "0,0\n1,0\n",
        &["--units", "ft"],
        "unknown unit \"ft\"",
    );
    fails_with(
        "conflict.json",
        r#"{"units":"m","points":[[0,0,0],[1,0,0]]}"#,
        &["--units", "mm"],
        "the file says its units are m but mm were asked for",
    );
    fails_with(
        "short.csv",
        "0,0\n50,0\n50,15\n0,15\n",
        &[],
        "the straight from the 90.0° corner at input line 2 to the 90.0° corner at input line 3 is 15.000 mm long, but the two corners' setbacks R'·tan(θ/2) at R' = 11.46 mm need 22.914 mm: make it 7.914 mm longer",
    );
    // RDP's fit names the straight that cannot hold both setbacks.
    fails_with(
        "short-rdp.csv",
        "0,0\n50,0\n50,15\n0,15\n",
        &["--fit", "rdp"],
        "bend 1: the straight between this bend and bend 2 is 15.000 mm long but the setbacks R·tan(θ/2) of the released arcs need 22.914 mm (7.914 mm missing) (the vertex from input line 2)",
    );
    fails_with(
        "tol.csv",
        "0,0\n1,0\n",
        &["--tolerance", "0"],
        "tolerance must be positive",
    );
    let out = wirebend(&["bendset", "does-not-exist.csv"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(stderr(&out).contains("cannot read does-not-exist.csv"));
}

#[test]
fn duplicates_are_reported_and_merges_are_listed() {
    let path = temp_file("dups.csv", "0,0\n0,0\n50,0\n52,4\n52,50\n52,50\n");
    // Merging is RDP's remedy; the minimax fit never leaves a straight too short.
    let out = wirebend(&[
        "bendset",
        path.to_str().unwrap(),
        "--merge-short",
        "--fit",
        "rdp",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.contains("removed 2 consecutive duplicate points"),
        "{text}"
    );
    assert!(text.contains("merged bends 1 and 2"), "{text}");
    assert!(text.contains("1 bend:"), "{text}");
}

/// A fit that fails near sharp corners says where, and does not call a corner a turn
/// tighter than the wire (three points a millimetre apart round a corner make a tiny
/// circle): a hook whose 90° corner sits below a 53° one that runs into an elliptic turn.
#[test]
fn a_fit_failing_at_a_corner_names_the_corner_not_a_tight_turn() {
    let mut text = String::new();
    let mut push = |p: [f64; 3]| text.push_str(&format!("{:.4},{:.4},{:.4}\n", p[0], p[1], p[2]));
    for k in 0..=20 {
        push([4.0 * k as f64, 0.0, 0.0]);
    }
    for k in 1..=20 {
        push([80.0, 0.0, 2.0 * k as f64]);
    }
    let mut last = [80.0, 0.0, 40.0];
    for k in 1..=30 {
        let t = std::f64::consts::PI * k as f64 / 30.0;
        last = [
            80.0 + 10.0 * t.sin(),
            25.0 - 25.0 * t.cos(),
            40.0 + 7.5 * t.sin(),
        ];
        push(last);
    }
    for k in 1..=20 {
        push([last[0] - 1.5 * k as f64, last[1], last[2]]);
    }
    fails_with(
        "corner-hook.csv",
        &text,
        &["--tolerance", "0.7"],
        "the fit could not bring the part within 0.700 mm of the curve",
    );
    let o = wirebend(&[
        "bendset",
        temp_file("corner-hook.csv", &text).to_str().unwrap(),
        "--tolerance",
        "0.7",
    ]);
    assert!(
        stderr(&o).contains("° corner at input line 21")
            || stderr(&o).contains("° corner at input line 41"),
        "{}",
        stderr(&o)
    );
    assert!(
        !stderr(&o).contains("tighter than the wire can follow"),
        "{}",
        stderr(&o)
    );
}
