//! Absurd machine, cell and material numbers are refused with the key and its range;
//! what is accepted plans a part that `check --exhaustive` passes.
mod common;
use common::{stdout, wirebend};

/// Every numeric key of `table` outside `skip` (dotted paths), with its path.
fn numeric_keys(v: &toml::Value, path: &str, skip: &[&str], out: &mut Vec<String>) {
    match v {
        toml::Value::Table(t) => {
            for (k, x) in t {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                if !skip.iter().any(|s| p.starts_with(s)) {
                    numeric_keys(x, &p, skip, out);
                }
            }
        }
        toml::Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                numeric_keys(x, &format!("{path}.{i}"), skip, out);
            }
        }
        toml::Value::Float(_) | toml::Value::Integer(_) => out.push(path.to_string()),
        _ => {}
    }
}

fn set(v: &mut toml::Value, path: &str, x: f64) {
    let mut at = v;
    for k in path.split('.') {
        at = match k.parse::<usize>() {
            Ok(i) if at.is_array() => &mut at.as_array_mut().expect("an array")[i],
            _ => at.get_mut(k).expect("the key exists"),
        };
    }
    *at = if at.is_integer() {
        toml::Value::Integer(x.clamp(i64::MIN as f64, i64::MAX as f64) as i64)
    } else {
        toml::Value::Float(x)
    };
}

#[test]
fn absurd_numbers_are_refused_and_the_rest_plans_and_checks() {
    let dir = std::env::temp_dir().join(format!("wirebend-plausible-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let machine = dir.join("machine.toml");
    let cell = dir.join("cell.toml");
    let material = dir.join("material.toml");
    assert!(
        wirebend(&["machine", "--dump", machine.to_str().unwrap()])
            .status
            .success()
    );
    assert!(
        wirebend(&["reach", "--dump-cell", cell.to_str().unwrap()])
            .status
            .success()
    );
    assert!(
        wirebend(&[
            "material",
            "--dump",
            "galvanised-steel-1.6",
            material.to_str().unwrap()
        ])
        .status
        .success()
    );
    let (mut refused, mut planned) = (0, 0);
    // Body parts and obstacles are shapes anywhere in a 5 m cell; their numbers are
    // checked for reach only, and a measured law's numbers for their own rules.
    let files = [
        (&machine, "--machine", vec!["part", "body"]),
        (&cell, "--cell", vec!["obstacles", "home_deg"]),
        (
            &material,
            "--material",
            vec!["measurements", "springback", "diameter_mm"],
        ),
    ];
    for (file, flag, skip) in files {
        let original: toml::Value =
            toml::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
        let mut keys = Vec::new();
        numeric_keys(&original, "", &skip, &mut keys);
        assert!(keys.len() >= 4, "{flag}: {keys:?}");
        for key in keys {
            for x in [1e-300, 1e308, -1.0, 0.0] {
                let mut v = original.clone();
                set(&mut v, &key, x);
                let edited = dir.join(format!(
                    "edited-{}",
                    file.file_name().unwrap().to_str().unwrap()
                ));
                std::fs::write(&edited, toml::to_string(&v).unwrap()).unwrap();
                let out = dir.join("out");
                let o = wirebend(&[
                    "plan",
                    "examples/square.csv",
                    flag,
                    edited.to_str().unwrap(),
                    "-o",
                    out.to_str().unwrap(),
                    "--quiet",
                    "--time-limit",
                    "20",
                ]);
                match o.status.code() {
                    Some(1) => refused += 1,
                    Some(0) => {
                        let c = wirebend(&[
                            "check",
                            "--exhaustive",
                            out.join("plan.json").to_str().unwrap(),
                        ]);
                        assert_eq!(c.status.code(), Some(0), "{key} = {x}: {}", stdout(&c));
                        planned += 1;
                    }
                    // No plan for that cell is an honest answer too.
                    Some(2 | 3) => planned += 1,
                    other => panic!("{key} = {x}: exit {other:?}"),
                }
                let big = x == 1e308;
                assert!(
                    !(big && o.status.code() == Some(0)),
                    "{key} = 1e308 accepted"
                );
            }
        }
    }
    println!("{refused} refused, {planned} planned");
    assert!(refused > planned, "{refused} refused, {planned} planned");
}

/// A machine whose rollers hold the wire so close that the punch would have to start
/// inside the die to meet it (a 15 mm centre roller at the 23.5 mm centre distance) is
/// refused when it is loaded, with the angles, not planned into "no order exists".
#[test]
fn a_machine_whose_punch_cannot_reach_the_wire_is_refused_with_why() {
    let dir = std::env::temp_dir().join(format!("wirebend-reach-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let dump = dir.join("machine.toml");
    let o = wirebend(&["machine", "--dump", dump.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    let text = std::fs::read_to_string(&dump).unwrap();
    let big = text.replace("centre_radius_mm = 10.0", "centre_radius_mm = 15.0");
    assert_ne!(big, text);
    std::fs::write(&dump, big).unwrap();
    let o = wirebend(&[
        "plan",
        "examples/square.csv",
        "--machine",
        dump.to_str().unwrap(),
        "-o",
        dir.join("out").to_str().unwrap(),
    ]);
    let err = common::stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{}{err}", stdout(&o));
    // acos((15 + 6.5 + 1.6) / 23.5) = 10.586°, twice that where the punch meets the wire.
    assert!(err.contains("cannot reach a 1.600 mm wire"), "{err}");
    assert!(
        err.contains("21.173°") && err.contains("inside the die's 32.114°"),
        "{err}"
    );
}
