//! plan.json is read exactly as written: every key deleted from a planned plan, and an
//! unknown key added to every object, is refused when the plan is read, naming the key.
mod common;
use common::{stdout, wirebend};
use serde_json::Value;

/// Paths to every object in `v` (of arrays, the first element only).
fn objects(v: &Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        Value::Object(map) => {
            out.push(path.clone());
            for (k, child) in map {
                path.push(k.clone());
                objects(child, path, out);
                path.pop();
            }
        }
        Value::Array(items) => {
            if let Some(first) = items.first() {
                path.push("0".into());
                objects(first, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn at<'a>(v: &'a mut Value, path: &[String]) -> &'a mut Value {
    path.iter().fold(v, |v, k| match v {
        Value::Array(items) => &mut items[k.parse::<usize>().unwrap()],
        other => &mut other[k.as_str()],
    })
}

#[test]
fn every_key_is_required_and_no_unknown_key_is_read() {
    let dir = std::env::temp_dir().join(format!("wirebend-fields-{}", std::process::id()));
    let o = wirebend(&[
        "plan",
        "examples/square.csv",
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    let text = std::fs::read_to_string(dir.join("plan.json")).unwrap();
    let pristine: Value = serde_json::from_str(&text).unwrap();
    let mut paths = Vec::new();
    objects(&pristine, &mut Vec::new(), &mut paths);
    let (mut deleted, mut added) = (0, 0);
    let mut read_anyway = Vec::new();
    for path in &paths {
        let keys: Vec<String> = match at(&mut pristine.clone(), path) {
            Value::Object(map) => map.keys().cloned().collect(),
            _ => unreachable!(),
        };
        // Tables keyed by name (phase timings) are open by design.
        if path.last().is_some_and(|k| k == "phase_seconds") {
            continue;
        }
        for key in &keys {
            let mut v = pristine.clone();
            if let Value::Object(map) = at(&mut v, path) {
                map.remove(key);
            }
            deleted += 1;
            match wirebend::plan::verify::parse(&v.to_string(), "plan.json") {
                Ok(_) => read_anyway.push(format!("{}.{key} deleted", path.join("."))),
                // A struct's field is named; an enum's tag (a shape's kind) leaves an
                // empty value, refused where it stands.
                Err(e) => {
                    let e = e.to_string();
                    assert!(
                        e.contains(&format!("`{key}`")) || e.contains("expected value"),
                        "{}.{key}: {e}",
                        path.join(".")
                    );
                }
            }
        }
        let mut v = pristine.clone();
        if let Value::Object(map) = at(&mut v, path) {
            map.insert("surplus_key".into(), Value::from(1));
        }
        added += 1;
        if wirebend::plan::verify::parse(&v.to_string(), "plan.json").is_ok() {
            read_anyway.push(format!("{}.surplus_key added", path.join(".")));
        }
    }
    eprintln!("{deleted} keys deleted, {added} objects given an unknown key");
    assert!(deleted > 100 && added > 30, "{deleted} {added}");
    // The cell, machine, material and hooks files may leave these out (each has a
    // documented default); embedded in plan.json, deleting one either reads as the same
    // plan (the default is what was written) or changes its content, which `check`
    // reports by the plan id.
    let file_defaults = [
        "cell.home_deg",
        "cell.obstacle",
        "hooks.",
        "machine.drive.gear_efficiency",
        "machine.drive.motor_torque_nm",
        "material.angle_sigma_deg",
        "material.springback.both",
    ];
    let (defaulted, unexpected): (Vec<String>, Vec<String>) = read_anyway
        .into_iter()
        .partition(|r| r.ends_with(" deleted") && file_defaults.iter().any(|d| r.starts_with(d)));
    assert!(unexpected.is_empty(), "read anyway: {unexpected:?}");
    for r in defaulted {
        let path: Vec<String> = r
            .trim_end_matches(" deleted")
            .split('.')
            .map(String::from)
            .collect();
        let (key, parent) = path.split_last().unwrap();
        let mut v = pristine.clone();
        if let Value::Object(map) = at(&mut v, parent) {
            map.remove(key);
        }
        // A default equal to what was written reads as the same plan: nothing changed.
        let same = wirebend::plan::verify::parse(&v.to_string(), "plan.json").unwrap()
            == wirebend::plan::verify::parse(&text, "plan.json").unwrap();
        if same {
            continue;
        }
        let f = dir.join("deleted.json");
        std::fs::write(&f, serde_json::to_string_pretty(&v).unwrap() + "\n").unwrap();
        let c = wirebend(&["check", f.to_str().unwrap()]);
        assert_eq!(c.status.code(), Some(2), "{r}: {}", stdout(&c));
        assert!(
            stdout(&c).contains("changed after it was written"),
            "{r}: {}",
            stdout(&c)
        );
    }
}
