//! Outcomes a shop can act on: `--best` keeps what it found, impossible parts are proved
//! impossible instead of running to the limit, failures speak the user's terms, and a
//! reader that goes away ends the run quietly. (The cycle by mode and what to cut are
//! tests/cli_plan.rs's.)
mod common;

use common::{stdout, wirebend};
use std::path::{Path, PathBuf};

fn out_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("wirebend-outcomes-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

fn plan_json(dir: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap()
}

/// The ranked search's order: fewer regrasps, then fewer pick-and-places, then the
/// shorter cycle.
fn rank(plan: &serde_json::Value) -> (u64, u64, f64) {
    (
        plan["grasps"].as_array().unwrap().len() as u64,
        plan["stats"]["pick_and_places"].as_u64().unwrap(),
        plan["stats"]["cycle_time"].as_f64().unwrap(),
    )
}

#[test]
fn best_returns_a_checked_plan_no_worse_than_the_default() {
    let part = "tests/data/parts/basket_handle.csv";
    let first = out_dir("basket-default");
    let o = wirebend(&["plan", part, "-o", first.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    let best = out_dir("basket-best");
    let o = wirebend(&[
        "plan",
        part,
        "--best",
        "--time-limit",
        "30",
        "-o",
        best.to_str().unwrap(),
    ]);
    let text = stdout(&o);
    assert_eq!(o.status.code(), Some(0), "{text}");
    assert!(
        text.contains("--best:") && text.contains("not proved optimal"),
        "{text}"
    );
    let check = wirebend(&["check", best.join("plan.json").to_str().unwrap()]);
    assert_eq!(check.status.code(), Some(0), "{}", stdout(&check));
    let (b, d) = (rank(&plan_json(&best)), rank(&plan_json(&first)));
    assert!(
        b.partial_cmp(&d) != Some(std::cmp::Ordering::Greater),
        "--best {b:?} is worse than the default {d:?}"
    );
    // The lower bound it states: recomputed from the plan's own steps, it lies below
    // the machine time of this plan and of the default's.
    let bound = stated_bound(&text);
    for plan in [plan_json(&best), plan_json(&first)] {
        let (at_least, machine) = machine_bound_and_time(&plan);
        assert!(
            (at_least - bound).abs() < 0.051,
            "{at_least} vs {bound}: {text}"
        );
        assert!(at_least <= machine + 1e-9, "{at_least} > {machine}");
        assert!(bound <= plan["stats"]["cycle_time"].as_f64().unwrap());
    }
}

/// The "no order takes less than X s" of `--best`'s note.
fn stated_bound(text: &str) -> f64 {
    let after = text
        .split("no order takes less than ")
        .nth(1)
        .unwrap_or_else(|| panic!("no lower bound stated: {text}"));
    after.split(' ').next().unwrap().parse().unwrap()
}

/// Twice each step's commanded angle at the punch's speed, summed (the bound's own
/// definition, from the plan's numbers: symmetric springback, so the direction does
/// not change it), and the machine time the plan spends; each step winds at least
/// its commanded angle.
fn machine_bound_and_time(plan: &serde_json::Value) -> (f64, f64) {
    let speed = plan["machine"]["drive"]["punch_speed_deg_per_s"]
        .as_f64()
        .unwrap()
        .to_radians();
    let (mut bound, mut time) = (0.0, 0.0);
    for step in plan["sequence"].as_array().unwrap() {
        let f = |k: &str| step[k].as_f64().unwrap();
        let wound = (f("punch_end") - f("punch_start")).abs();
        assert!(wound >= f("commanded_angle").abs() - 1e-9, "{step}");
        bound += 2.0 * f("commanded_angle").abs() / speed;
        time += f("duration");
    }
    (bound, time)
}

/// A failed plan's verdict, what a snapshot keeps. Which start the report found, and so
/// which bend it names as blocked, depends on how far its greedy search got in its time:
/// only their presence, in the user's terms, is pinned.
fn verdict_lines(text: &str) -> String {
    assert!(text.contains("\nlongest feasible start: bends "), "{text}");
    let blocked = text
        .lines()
        .find(|l| l.starts_with("blocked at bend "))
        .unwrap_or_else(|| panic!("no blocked line: {text}"));
    assert!(blocked.contains("(near input line "), "{blocked}");
    text.lines()
        .filter(|l| l.starts_with("no plan"))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn a_spring_whose_turns_meet_the_rollers_is_proved_impossible() {
    let dir = out_dir("tight-spring");
    let o = wirebend(&[
        "plan",
        "tests/data/parts/spring_r15_p10.csv",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let text = stdout(&o);
    assert_eq!(o.status.code(), Some(2), "{text}");
    assert!(text.contains("no plan exists"), "{text}");
    assert!(
        text.contains("a longer --time-limit would not help"),
        "{text}"
    );
    // Every fit tried is named with why it has no plan: the other held end at the
    // tolerance asked too, not only the finer fits.
    assert!(
        text.contains("every other fit tried has no plan either: at 1.000 mm, 12 bends, holding its end: bend "),
        "{text}"
    );
    assert!(
        text.contains("at 0.800 mm, 14 bends, holding its start"),
        "{text}"
    );
    let plan = plan_json(&dir);
    assert_eq!(plan["status"], "no_plan", "{}", plan["status"]);
}

#[test]
fn a_two_turn_spiral_ends_with_a_plan_or_a_proof() {
    let dir = out_dir("spiral");
    let o = wirebend(&[
        "plan",
        "tests/data/parts/spiral_r55_r18.csv",
        "--time-limit",
        "60",
        "-o",
        dir.to_str().unwrap(),
    ]);
    let text = stdout(&o);
    assert!(
        matches!(o.status.code(), Some(0) | Some(2)),
        "the spiral ran to its limit: {text}"
    );
}

#[test]
fn failures_start_with_what_blocks_where_and_whether_to_wait() {
    let mut got = String::new();
    for (part, args) in [
        ("tests/data/parts/spring_r15_p10.csv", vec![]),
        (
            "tests/data/parts/spiral_r55_r18.csv",
            vec!["--hold", "start"],
        ),
    ] {
        let dir = out_dir("verdict");
        let mut all = vec!["plan", part, "-o", dir.to_str().unwrap()];
        all.extend(args.iter());
        let o = wirebend(&all);
        let text = stdout(&o);
        for internal in ["grasp ", "placement ", "s of it"] {
            assert!(!text.contains(internal), "{part}: {internal}: {text}");
        }
        got.push_str(&format!("$ wirebend plan {part} {}\n", args.join(" ")));
        got.push_str(&verdict_lines(&text));
        got.push_str("\n\n");
    }
    common::matches_snapshot("tests/snapshots/failures.txt", &got)
        .unwrap_or_else(|e| panic!("the failures' first lines {e}"));
}

#[test]
fn a_reader_that_goes_away_ends_the_run_quietly() {
    // `wirebend plan … | head -0`: the pipe closes before the first line is printed.
    let dir = out_dir("broken-pipe");
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_wirebend"))
        .args(["plan", "examples/pentagon.csv", "-o", dir.to_str().unwrap()])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

#[test]
fn an_end_whose_fit_fails_leaves_its_time_to_the_other() {
    // Held by its end, this spring's half circles are tighter than the wire follows, so
    // that fit fails at once; the start's search must get the whole limit, not half.
    // (A lower bound on the time taken: a slower machine only takes longer.)
    let dir = out_dir("sinuous-r12");
    let limit = 10.0;
    let started = std::time::Instant::now();
    let o = wirebend(&[
        "plan",
        "tests/data/parts/sinuous_r12_6wave.csv",
        "--time-limit",
        &limit.to_string(),
        "-o",
        dir.to_str().unwrap(),
    ]);
    let took = started.elapsed().as_secs_f64();
    let text = stdout(&o);
    assert_eq!(o.status.code(), Some(3), "{text}");
    assert!(
        text.contains("another held end or fit could not be fitted"),
        "{text}"
    );
    assert!(
        took > 0.8 * limit,
        "stopped after {took:.1} s of {limit} s: {text}"
    );
}
