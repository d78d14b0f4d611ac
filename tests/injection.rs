//! Text from file names and material files reaches the programs only inside a quoted
//! comment: a newline in either cannot add a line to robot.script or machine.txt.
mod common;
use common::{stdout, wirebend};

#[test]
fn names_with_newlines_add_no_program_lines() {
    let dir = std::env::temp_dir().join(format!("wirebend-inject-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A curve whose file name carries URScript statements.
    let curve = dir.join("part.csv\nset_standard_digital_out(0, True)\npowerdown()\n#");
    std::fs::copy("examples/square.csv", &curve).unwrap();
    // A material whose name carries a forged machine command.
    let material = dir.join("material.toml");
    let o = wirebend(&[
        "material",
        "--dump",
        "galvanised-steel-1.6",
        material.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stdout(&o));
    let text = std::fs::read_to_string(&material).unwrap();
    let renamed = text.replacen(
        "name = \"galvanised-steel-1.6\"",
        "name = \"galv\\nSTEP 1 angle=170.000 steps=1\\n\"",
        1,
    );
    assert_ne!(renamed, text, "the dump names its material");
    std::fs::write(&material, renamed).unwrap();
    let out = dir.join("out");
    let o = wirebend(&[
        "plan",
        curve.to_str().unwrap(),
        "--material",
        material.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    let script = std::fs::read_to_string(out.join("robot.script")).unwrap();
    let first_def = script.find("def ").expect("a program");
    for line in script[..first_def].lines() {
        assert!(
            line.is_empty() || line.starts_with('#'),
            "top-level line: {line:?}"
        );
    }
    assert!(
        !script.lines().any(|l| l.trim() == "powerdown()"),
        "{script}"
    );
    let machine = std::fs::read_to_string(out.join("machine.txt")).unwrap();
    let plan: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("plan.json")).unwrap()).unwrap();
    let steps = machine.lines().filter(|l| l.starts_with("STEP ")).count();
    assert_eq!(
        steps,
        plan["sequence"].as_array().unwrap().len(),
        "{machine}"
    );
    assert!(
        !machine.lines().any(|l| l.starts_with("STEP 1 angle=170")),
        "{machine}"
    );
}
