//! The reference bending-machine controller: reads a machine program (machine.txt,
//! docs/machine-protocol.md) and answers the robot's commands as a machine would, with
//! each command's time from the punch's speed. No I/O here: `wirebend machine-serve`
//! puts it behind a TCP socket.

use std::collections::BTreeMap;

/// One `STEP` line: the punch angles it turns through (deg) and whether it stays at its
/// end, clamping the wire, until `RELEASE`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLine {
    pub start: f64,
    pub end: f64,
    pub park: f64,
    pub hold: bool,
}

/// A machine program as the controller holds it (angles in degrees).
#[derive(Clone, Debug, PartialEq)]
pub struct Program {
    pub id: String,
    pub zero: f64,
    pub ready: BTreeMap<usize, f64>,
    pub steps: BTreeMap<usize, StepLine>,
    pub release: BTreeMap<usize, f64>,
    /// The punch's speed (deg/s), from the steps.
    pub speed: f64,
}

/// Reads machine.txt; errors name the line.
pub fn parse_program(text: &str, source: &str) -> Result<Program, String> {
    let mut id = None;
    let (mut zero, mut speed) = (None, None);
    let mut program = Program {
        id: String::new(),
        zero: 0.0,
        ready: BTreeMap::new(),
        steps: BTreeMap::new(),
        release: BTreeMap::new(),
        speed: 0.0,
    };
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let at = |m: String| format!("{source} line {}: {m}", n + 1);
        let mut words = line.split_whitespace();
        let command = words.next().unwrap_or_default();
        let rest: Vec<&str> = words.collect();
        let index = || -> Result<usize, String> {
            rest.first()
                .and_then(|w| w.parse().ok())
                .filter(|&k| k > 0)
                .ok_or_else(|| at(format!("{command} needs a step number")))
        };
        let value = |key: &str| -> Result<f64, String> {
            rest.iter()
                .find_map(|w| w.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
                .and_then(|v| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .ok_or_else(|| at(format!("{command} needs a number {key}=…")))
        };
        match command {
            "PLAN" => {
                let found = rest
                    .first()
                    .and_then(|w| w.strip_prefix("id="))
                    .filter(|v| !v.is_empty())
                    .ok_or_else(|| at("PLAN needs id=…".into()))?;
                id = Some(found.to_string());
            }
            "ZERO" => zero = Some(value("angle")?),
            "READY" => {
                program.ready.insert(index()?, value("angle")?);
            }
            "RELEASE" => {
                program.release.insert(index()?, value("angle")?);
            }
            "STEP" => {
                let v = value("speed")?;
                if v <= 0.0 {
                    return Err(at("the punch speed must be positive".into()));
                }
                speed = Some(v);
                let step = StepLine {
                    start: value("start")?,
                    end: value("end")?,
                    park: value("park")?,
                    hold: rest.contains(&"hold=1"),
                };
                program.steps.insert(index()?, step);
            }
            "RETURN" => {
                value("angle")?;
            }
            other => return Err(at(format!("unknown command {other:?}"))),
        }
    }
    program.id = id.ok_or_else(|| {
        format!("{source} has no PLAN id=… line (a machine program of format 4 or later has)")
    })?;
    program.zero = zero.ok_or_else(|| format!("{source} has no ZERO line"))?;
    program.speed = speed.ok_or_else(|| format!("{source} has no STEP line"))?;
    Ok(program)
}

/// The controller's answer to one command and how long the machine took (s).
#[derive(Clone, Debug, PartialEq)]
pub struct Reply {
    pub line: String,
    pub seconds: f64,
    /// What the punch did, for the log.
    pub note: String,
}

/// The machine's state between commands.
pub struct Controller {
    program: Program,
    angle: f64,
    handshake: bool,
    zeroed: bool,
    next_step: usize,
    held: Option<usize>,
}

impl Controller {
    pub fn new(program: Program) -> Controller {
        Controller {
            angle: program.zero,
            program,
            handshake: false,
            zeroed: false,
            next_step: 1,
            held: None,
        }
    }

    /// Turns the punch through `angles` (deg), returning the time taken and the path.
    fn turn(&mut self, angles: &[f64]) -> (f64, String) {
        let mut path = format!("{:.3}°", self.angle);
        let mut travel = 0.0;
        for &a in angles {
            travel += (a - self.angle).abs();
            self.angle = a;
            path += &format!(" → {a:.3}°");
        }
        (travel / self.program.speed, path)
    }

    /// Answers one command line.
    pub fn handle(&mut self, command: &str) -> Reply {
        match self.run(command.trim()) {
            Ok((seconds, note)) => Reply {
                line: format!("DONE {}", command.trim()),
                seconds,
                note,
            },
            Err(why) => Reply {
                line: format!("ERROR {why}"),
                seconds: 0.0,
                note: String::new(),
            },
        }
    }

    fn run(&mut self, command: &str) -> Result<(f64, String), String> {
        let mut words = command.split_whitespace();
        let verb = words.next().unwrap_or_default();
        let arg = words.next();
        if words.next().is_some() {
            return Err(format!("too many words in {command:?}"));
        }
        if verb == "PLAN" {
            let asked = arg.ok_or("PLAN needs the plan's id")?;
            if asked != self.program.id {
                return Err(format!(
                    "holding plan {}, not {}: load that plan's machine.txt",
                    self.program.id,
                    asked.chars().take(40).collect::<String>()
                ));
            }
            self.handshake = true;
            return Ok((0.0, format!("plan {asked}")));
        }
        if !self.handshake {
            return Err("no PLAN handshake yet: send PLAN <id> first".into());
        }
        let step = |k: Option<&str>| -> Result<usize, String> {
            k.and_then(|w| w.parse().ok())
                .ok_or_else(|| format!("{verb} needs a step number"))
        };
        match verb {
            "ZERO" => {
                self.no_argument(arg)?;
                self.not_held(verb)?;
                self.zeroed = true;
                Ok(self.turn(&[self.program.zero]))
            }
            _ if !self.zeroed => Err("not zeroed yet: send ZERO first".into()),
            "READY" => {
                let k = step(arg)?;
                self.not_held(verb)?;
                let a = *self
                    .program
                    .ready
                    .get(&k)
                    .ok_or_else(|| format!("the program has no READY {k}"))?;
                Ok(self.turn(&[a]))
            }
            "STEP" => {
                let k = step(arg)?;
                self.not_held(verb)?;
                if k != self.next_step {
                    return Err(format!(
                        "STEP {k} out of order: step {} is next",
                        self.next_step
                    ));
                }
                let s = *self
                    .program
                    .steps
                    .get(&k)
                    .ok_or_else(|| format!("the program has no STEP {k}"))?;
                self.next_step += 1;
                if s.hold {
                    self.held = Some(k);
                    Ok(self.turn(&[s.start, s.end]))
                } else {
                    Ok(self.turn(&[s.start, s.end, s.park]))
                }
            }
            "RELEASE" => {
                let k = step(arg)?;
                if self.held != Some(k) {
                    return Err(format!("step {k} does not hold the wire"));
                }
                let a = *self
                    .program
                    .release
                    .get(&k)
                    .ok_or_else(|| format!("the program has no RELEASE {k}"))?;
                self.held = None;
                Ok(self.turn(&[a]))
            }
            "RETURN" => {
                self.no_argument(arg)?;
                self.not_held(verb)?;
                Ok(self.turn(&[self.program.zero]))
            }
            other => Err(format!(
                "unknown command {:?}",
                other.chars().take(40).collect::<String>()
            )),
        }
    }

    fn no_argument(&self, arg: Option<&str>) -> Result<(), String> {
        match arg {
            Some(a) => Err(format!("unexpected {a:?}")),
            None => Ok(()),
        }
    }

    fn not_held(&self, verb: &str) -> Result<(), String> {
        match self.held {
            Some(k) => Err(format!(
                "the punch clamps the wire for step {k}: RELEASE {k} before {verb}"
            )),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PROGRAM: &str = "\
# a two-step program
PLAN id=0123456789abcdef
ZERO angle=180.000 steps=0
READY 1 angle=76.254 steps=-73775
STEP 1 bend=2 direction=positive bend_angle=90.000 commanded_angle=94.322 plate=39.627 start=79.254 end=173.576 park=76.254 start_steps=-71642 end_steps=-7642 park_steps=-73775 speed=30.0 hold=1
RELEASE 1 angle=76.254 steps=-73775
READY 2 angle=76.254 steps=-73775
STEP 2 bend=1 direction=positive bend_angle=45.000 commanded_angle=47.000 plate=39.627 start=79.254 end=126.254 park=76.254 start_steps=-71642 end_steps=-30000 park_steps=-73775 speed=30.0
RETURN angle=180.000 steps=0
";

    #[test]
    fn a_whole_run_is_answered_and_timed_from_the_punch_speed() {
        let mut c = Controller::new(parse_program(PROGRAM, "m.txt").unwrap());
        let mut total = 0.0;
        for cmd in [
            "PLAN 0123456789abcdef",
            "ZERO",
            "READY 1",
            "STEP 1",
            "RELEASE 1",
            "READY 2",
            "STEP 2",
            "RETURN",
        ] {
            let r = c.handle(cmd);
            assert_eq!(r.line, format!("DONE {cmd}"));
            total += r.seconds;
        }
        // Travel: 103.746 + 3 + 94.322 + 97.322 + 0 + 3 + 47 + 50 + 103.746 degrees.
        let travel = 103.746 + 3.0 + 94.322 + 97.322 + 3.0 + 47.0 + 50.0 + 103.746;
        assert!((total - travel / 30.0).abs() < 1e-9, "{total}");
    }

    #[test]
    fn the_handshake_order_and_the_clamp_are_enforced() {
        let mut c = Controller::new(parse_program(PROGRAM, "m.txt").unwrap());
        assert!(c.handle("ZERO").line.starts_with("ERROR no PLAN handshake"));
        assert!(
            c.handle("PLAN ffffffffffffffff")
                .line
                .starts_with("ERROR holding plan 0123")
        );
        assert!(c.handle("PLAN 0123456789abcdef").line.starts_with("DONE"));
        assert!(c.handle("STEP 1").line.starts_with("ERROR not zeroed"));
        c.handle("ZERO");
        assert!(c.handle("STEP 2").line.contains("out of order"));
        assert!(c.handle("STEP 1").line.starts_with("DONE"));
        assert!(c.handle("READY 2").line.contains("RELEASE 1 before READY"));
        assert!(c.handle("RELEASE 2").line.starts_with("ERROR"));
        assert!(c.handle("RELEASE 1").line.starts_with("DONE"));
        assert!(
            c.handle("powerdown()")
                .line
                .starts_with("ERROR unknown command")
        );
    }

    #[test]
    fn a_program_without_its_plan_id_is_refused_with_the_line() {
        let old = PROGRAM.replace("PLAN id=0123456789abcdef\n", "");
        assert!(
            parse_program(&old, "m.txt")
                .unwrap_err()
                .contains("no PLAN id")
        );
        let bad = PROGRAM.replace("start=79.254 end=173.576", "start=x end=173.576");
        assert!(
            parse_program(&bad, "m.txt")
                .unwrap_err()
                .contains("m.txt line 5")
        );
    }
}
