//! One plan, one set of files: plan.json, machine.txt, robot.script and bends.csv of a
//! run carry one id, `check` fails a set whose programs are not the plan's, and
//! `wirebend export` writes the set again byte for byte.
mod common;
use common::{stdout, wirebend};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

fn planned(curve: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wirebend-set-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let o = wirebend(&["plan", curve, "-o", dir.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    dir
}

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap()
}

/// The id as this test computes it: SHA-256 of plan.json as written with its id null.
fn id_of(plan_json: &str) -> (String, String) {
    let line = plan_json
        .lines()
        .find(|l| l.trim_start().starts_with("\"id\": "))
        .expect("plan.json has an id line");
    let recorded = line
        .split('"')
        .nth(3)
        .expect("the id is a string")
        .to_string();
    let unnamed = plan_json.replacen(line, "  \"id\": null,", 1);
    let digest = Sha256::digest(unnamed.as_bytes());
    let computed: String = digest.iter().take(8).map(|b| format!("{b:02x}")).collect();
    (recorded, computed)
}

#[test]
fn every_file_of_a_run_carries_the_plans_own_id() {
    let dir = planned("examples/square.csv", "ids");
    let (id, computed) = id_of(&read(&dir, "plan.json"));
    assert_eq!(id, computed, "the id is the content's hash");
    assert_eq!(id.len(), 16);
    let machine = read(&dir, "machine.txt");
    assert!(
        machine.lines().any(|l| l == format!("PLAN id={id}")),
        "{machine}"
    );
    let first_command = machine.lines().find(|l| !l.starts_with('#')).unwrap();
    assert_eq!(first_command, format!("PLAN id={id}"));
    assert!(read(&dir, "bends.csv").ends_with(&format!("# plan {id}\n")));
    // robot.script asks for it before anything moves or the machine zeroes.
    let script = read(&dir, "robot.script");
    let at = |needle: &str| script.find(needle).unwrap_or(usize::MAX);
    let ask = at(&format!("wb_machine(\"PLAN {id}\")"));
    assert!(ask < usize::MAX, "no handshake in robot.script");
    let body = at("def wirebend_program");
    let first_after_body =
        |needle: &str| script[body..].find(needle).map_or(usize::MAX, |i| body + i);
    for later in ["wb_machine(\"ZERO\")", "movej(", "movel(", "servoj("] {
        assert!(
            ask < first_after_body(later),
            "{later} comes before the handshake"
        );
    }
    let c = wirebend(&["check", dir.join("plan.json").to_str().unwrap()]);
    assert_eq!(c.status.code(), Some(0), "{}", stdout(&c));
}

#[test]
fn check_fails_a_machine_program_edited_deleted_or_from_another_plan() {
    let dir = planned("examples/square.csv", "square");
    let other = planned("examples/pentagon.csv", "pentagon");
    let plan = dir.join("plan.json");
    let check = |extra: &[&str]| {
        let mut args = vec!["check", plan.to_str().unwrap()];
        args.extend_from_slice(extra);
        let c = wirebend(&args);
        (c.status.code(), stdout(&c))
    };
    let good = read(&dir, "machine.txt");

    // One commanded angle changed by hand.
    let edited = good.replacen("commanded_angle=", "commanded_angle=1", 1);
    assert_ne!(edited, good);
    std::fs::write(dir.join("machine.txt"), &edited).unwrap();
    let (code, text) = check(&[]);
    assert_eq!(code, Some(2), "{text}");
    assert!(
        text.contains("machine.txt is not the one plan.json writes"),
        "{text}"
    );
    assert!(text.contains("line "), "{text}");

    // Deleted.
    std::fs::remove_file(dir.join("machine.txt")).unwrap();
    let (code, text) = check(&[]);
    assert_eq!(code, Some(2), "{text}");
    assert!(text.contains("machine.txt is missing"), "{text}");

    // Another plan's.
    std::fs::copy(other.join("machine.txt"), dir.join("machine.txt")).unwrap();
    let (other_id, _) = id_of(&read(&other, "plan.json"));
    let (code, text) = check(&[]);
    assert_eq!(code, Some(2), "{text}");
    assert!(
        text.contains(&format!("it names plan {other_id}")),
        "{text}"
    );

    // plan.json alone still verifies; the set does again once it is rebuilt.
    let (code, text) = check(&["--plan-only"]);
    assert_eq!(code, Some(0), "{text}");
    let e = wirebend(&["export", plan.to_str().unwrap()]);
    assert_eq!(e.status.code(), Some(0), "{}", stdout(&e));
    assert_eq!(read(&dir, "machine.txt"), good);
    let (code, text) = check(&[]);
    assert_eq!(code, Some(0), "{text}");
}

#[test]
fn an_edited_plan_json_no_longer_matches_its_id() {
    let dir = planned("examples/square.csv", "edited");
    let text = read(&dir, "plan.json");
    // An edit that changes nothing the verifier measures: the source's name.
    let edited = text.replacen("examples/square.csv", "examples/./square.csv", 1);
    assert_ne!(edited, text);
    std::fs::write(dir.join("plan.json"), edited).unwrap();
    let c = wirebend(&["check", dir.join("plan.json").to_str().unwrap()]);
    let out = stdout(&c);
    assert_eq!(c.status.code(), Some(2), "{out}");
    assert!(out.contains("changed after it was written"), "{out}");
}

#[test]
fn export_writes_the_set_again_byte_for_byte() {
    let dir = planned("examples/pentagon.csv", "export");
    let copy = dir.join("again");
    let e = wirebend(&[
        "export",
        dir.join("plan.json").to_str().unwrap(),
        "-o",
        copy.to_str().unwrap(),
    ]);
    assert_eq!(e.status.code(), Some(0), "{}", stdout(&e));
    for name in [
        "plan.json",
        "machine.txt",
        "robot.script",
        "bends.csv",
        "plan.html",
    ] {
        assert!(read(&dir, name) == read(&copy, name), "{name} differs");
    }
}

#[test]
fn export_in_another_motion_mode_is_verified_and_named_anew() {
    let dir = planned("examples/square.csv", "mode");
    let copy = dir.join("movej");
    let e = wirebend(&[
        "export",
        dir.join("plan.json").to_str().unwrap(),
        "-o",
        copy.to_str().unwrap(),
        "--robot-motion",
        "movej",
    ]);
    assert_eq!(e.status.code(), Some(0), "{}", stdout(&e));
    assert!(read(&copy, "robot.script").contains("# Motion mode: movej "));
    let (old, _) = id_of(&read(&dir, "plan.json"));
    let (new, computed) = id_of(&read(&copy, "plan.json"));
    assert_ne!(old, new);
    assert_eq!(new, computed);
    let c = wirebend(&["check", copy.join("plan.json").to_str().unwrap()]);
    assert_eq!(c.status.code(), Some(0), "{}", stdout(&c));
}
