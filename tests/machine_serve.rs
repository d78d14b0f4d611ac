//! The reference machine controller over TCP on loopback: the command sequence
//! robot.script sends (read from the script) is answered `DONE` throughout by the
//! controller holding that plan's machine.txt, and the handshake is refused by one
//! holding another plan's.
mod common;
use common::stdout;
use std::io::{BufRead, BufReader, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

fn planned(curve: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("wirebend-serve-{}-{name}", std::process::id()));
    let o = common::wirebend(&["plan", curve, "-o", dir.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    dir
}

/// `wirebend machine-serve` on a free loopback port, stopping after one connection;
/// the child and the port it printed.
fn serve(program: &Path) -> (Child, u16, BufReader<std::process::ChildStdout>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_wirebend"))
        .args([
            "machine-serve",
            program.to_str().unwrap(),
            "--port",
            "0",
            "--time-scale",
            "0",
            "--once",
        ])
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    out.read_line(&mut first).unwrap();
    let port = first
        .trim()
        .rsplit(':')
        .next()
        .and_then(|p| p.parse().ok())
        .unwrap_or_else(|| panic!("no port in {first:?}"));
    assert!(first.contains("listening on 127.0.0.1:"), "{first}");
    (child, port, out)
}

/// Every command robot.script sends the machine, in order: its `wb_machine("…")` calls
/// (the script is one straight run of them).
fn commands_of(script: &str) -> Vec<String> {
    script
        .lines()
        .filter_map(|l| l.trim().strip_prefix("wb_machine(\""))
        .filter_map(|rest| rest.strip_suffix("\")"))
        .map(str::to_string)
        .collect()
}

fn talk(port: u16, commands: &[String]) -> Vec<String> {
    let stream = TcpStream::connect(("127.0.0.1", port)).unwrap();
    stream
        .set_read_timeout(Some(Duration::from_secs(10)))
        .unwrap();
    let mut writer = stream.try_clone().unwrap();
    let mut reader = BufReader::new(stream);
    commands
        .iter()
        .map(|c| {
            writer.write_all(format!("{c}\n").as_bytes()).unwrap();
            let mut reply = String::new();
            reader.read_line(&mut reply).unwrap();
            reply.trim().to_string()
        })
        .collect()
}

#[test]
fn the_robot_programs_commands_are_all_done_by_its_own_machine_program() {
    // The letter S has a regrasp: a held STEP and its RELEASE.
    let dir = planned("examples/parts/letter_s.csv", "s");
    let script = std::fs::read_to_string(dir.join("robot.script")).unwrap();
    let commands = commands_of(&script);
    assert!(commands[0].starts_with("PLAN "), "{commands:?}");
    assert!(commands.iter().any(|c| c.starts_with("RELEASE")));
    assert_eq!(commands.last().map(String::as_str), Some("RETURN"));
    let (mut child, port, _log) = serve(&dir.join("machine.txt"));
    let replies = talk(port, &commands);
    for (c, r) in commands.iter().zip(&replies) {
        assert_eq!(r, &format!("DONE {c}"));
    }
    assert!(child.wait().unwrap().success());
}

#[test]
fn a_controller_holding_another_plan_refuses_the_handshake() {
    let ours = planned("examples/square.csv", "square");
    let theirs = planned("examples/pentagon.csv", "pentagon");
    let script = std::fs::read_to_string(ours.join("robot.script")).unwrap();
    let commands = commands_of(&script);
    let (mut child, port, _log) = serve(&theirs.join("machine.txt"));
    let replies = talk(port, &commands[..2]);
    assert!(replies[0].starts_with("ERROR holding plan"), "{replies:?}");
    // Nothing runs without the handshake.
    assert!(
        replies[1].starts_with("ERROR no PLAN handshake"),
        "{replies:?}"
    );
    drop(replies);
    child.kill().ok();
    child.wait().ok();
}
