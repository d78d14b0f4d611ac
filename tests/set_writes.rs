//! A run's files change as one set: runs killed at random moments and runs racing into
//! one folder leave a set whose ids agree and that `check` passes, and no temporaries.
mod common;
use common::stdout;
use rand::{Rng, SeedableRng};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

/// Trials per test: `WIREBEND_SET_TRIALS` overrides the default (docs/plan-format.md
/// gives a run of 200).
fn trials(default: usize) -> usize {
    std::env::var("WIREBEND_SET_TRIALS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

fn plan_into(dir: &Path, curve: &str) -> std::process::Child {
    Command::new(env!("CARGO_BIN_EXE_wirebend"))
        .args(["plan", curve, "-o", dir.to_str().unwrap(), "--quiet"])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

/// The set in `dir` checks (after `check` has completed any interrupted write) and no
/// temporary file, journal or lock is left.
fn whole_and_clean(dir: &Path, when: &str) {
    let plan = dir.join("plan.json");
    if plan.exists() {
        let c = common::wirebend(&["check", plan.to_str().unwrap()]);
        assert_eq!(c.status.code(), Some(0), "{when}: {}", stdout(&c));
    }
    let left: Vec<String> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .flatten()
                .map(|e| e.file_name().to_string_lossy().to_string())
                .filter(|n| n.starts_with('.') || n.ends_with(".tmp"))
                .collect()
        })
        .unwrap_or_default();
    assert!(left.is_empty(), "{when}: left behind {left:?}");
}

#[test]
fn runs_killed_at_random_moments_leave_one_whole_set() {
    let dir = std::env::temp_dir().join(format!("wirebend-kill-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut rng = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(31);
    // Square and pentagon alternate, so a mix of two runs would show.
    for k in 0..trials(24) {
        let curve = if k % 2 == 0 {
            "examples/square.csv"
        } else {
            "examples/pentagon.csv"
        };
        let mut child = plan_into(&dir, curve);
        std::thread::sleep(Duration::from_millis(rng.random_range(0..400)));
        let _ = child.kill();
        let _ = child.wait();
        whole_and_clean(&dir, &format!("run {k} killed"));
    }
}

#[test]
fn runs_racing_into_one_folder_leave_one_whole_set() {
    let dir = std::env::temp_dir().join(format!("wirebend-race-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    for k in 0..trials(8) {
        let a = plan_into(&dir, "examples/square.csv");
        let b = plan_into(&dir, "examples/pentagon.csv");
        for child in [a, b] {
            let o = child.wait_with_output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(
                o.status.success() || err.contains("another wirebend run"),
                "race {k}: {err}"
            );
        }
        whole_and_clean(&dir, &format!("race {k}"));
    }
}
