//! The robot's program (robot.script): one URScript function that runs the whole cell.
//! Motions are `movej` to joint targets only, never poses, so the controller cannot
//! pick another IK branch; each segment's duration comes from the plan's trajectory.
//! The gripper and the bending machine are driven through hook functions whose bodies
//! come from [`ScriptHooks`] (docs/machine-protocol.md).

use crate::geom::Vec3;
use crate::plan::document::{Plan, Status};
use crate::plan::motion_level::LegKind;
use serde::{Deserialize, Serialize};
use std::fmt::Write;

/// What the generated program calls for the gripper and how it reaches the machine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScriptHooks {
    /// URScript statements that open / close the gripper and wait (default: the
    /// Robotiq Gripper URCap's functions).
    pub gripper_open: String,
    pub gripper_close: String,
    /// The bending machine controller's TCP text socket.
    pub machine_host: String,
    pub machine_port: u16,
    /// Seconds to wait for the machine to finish one command.
    pub machine_timeout: f64,
    /// Joint acceleration and speed (rad/s², rad/s) of the first move to the load pose,
    /// from wherever the robot stands.
    pub first_move_acceleration: f64,
    pub first_move_speed: f64,
}

impl Default for ScriptHooks {
    fn default() -> Self {
        ScriptHooks {
            gripper_open: "rq_open_and_wait()".into(),
            gripper_close: "rq_close_and_wait()".into(),
            machine_host: "192.168.1.20".into(),
            machine_port: 30010,
            machine_timeout: 120.0,
            first_move_acceleration: 0.5,
            first_move_speed: 0.5,
        }
    }
}

impl ScriptHooks {
    pub fn from_toml(text: &str, source: &str) -> crate::Result<ScriptHooks> {
        let hooks: ScriptHooks =
            toml::from_str(text).map_err(|e| crate::Error::Invalid(format!("{source}: {e}")))?;
        hooks.validate().map_err(|message| crate::Error::Input {
            file: source.into(),
            message,
        })?;
        Ok(hooks)
    }

    /// Every value that reaches the program is checked, so no text from the file can
    /// become a statement of its own: the gripper hooks must be one function call with
    /// plain arguments, the host a host name or IPv4 address, the numbers finite and in
    /// range.
    pub fn validate(&self) -> Result<(), String> {
        for (key, call) in [
            ("gripper_open", &self.gripper_open),
            ("gripper_close", &self.gripper_close),
        ] {
            if !is_plain_call(call) {
                return Err(format!(
                    "{key} must be one URScript function call such as rq_open_and_wait() (a name, then arguments of letters, digits, _ . , + - and spaces in parentheses), got {:?}",
                    call.chars().take(60).collect::<String>()
                ));
            }
        }
        let host = &self.machine_host;
        if host.is_empty()
            || host.len() > 253
            || !host
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '.' || c == '-')
            || host.starts_with(['-', '.'])
        {
            return Err(format!(
                "machine_host must be a host name or IPv4 address (letters, digits, dots, hyphens), got {:?}",
                host.chars().take(60).collect::<String>()
            ));
        }
        if self.machine_port == 0 {
            return Err("machine_port must be 1 to 65535".into());
        }
        for (key, v, max) in [
            ("machine_timeout", self.machine_timeout, 3600.0),
            (
                "first_move_acceleration",
                self.first_move_acceleration,
                10.0,
            ),
            ("first_move_speed", self.first_move_speed, 3.2),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                return Err(format!(
                    "{key} must be a positive number up to {max}, got {v}"
                ));
            }
        }
        Ok(())
    }
}

/// `name(args)` with an identifier name and arguments of letters, digits, `_ . , + -`
/// and spaces only: no quotes, no newlines, no second statement.
fn is_plain_call(s: &str) -> bool {
    let Some((name, rest)) = s.split_once('(') else {
        return false;
    };
    let Some(args) = rest.strip_suffix(')') else {
        return false;
    };
    let ident = !name.is_empty()
        && name.len() <= 64
        && name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    ident
        && args.len() <= 200
        && args
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || " _.,+-".contains(c))
}

fn joints(q: &[f64; 6]) -> String {
    let parts: Vec<String> = q.iter().map(|v| format!("{v:.6}")).collect();
    format!("[{}]", parts.join(", "))
}

fn is_corner(a: &[f64; 6], b: &[f64; 6], c: &[f64; 6]) -> bool {
    let u: [f64; 6] = std::array::from_fn(|i| b[i] - a[i]);
    let w: [f64; 6] = std::array::from_fn(|i| c[i] - b[i]);
    let dot: f64 = (0..6).map(|i| u[i] * w[i]).sum();
    let nu = u.iter().map(|x| x * x).sum::<f64>().sqrt();
    let nw = w.iter().map(|x| x * x).sum::<f64>().sqrt();
    nu == 0.0 || nw == 0.0 || dot < nu * nw * crate::motion::CORNER.cos()
}

fn kind_text(k: LegKind) -> &'static str {
    match k {
        LegKind::Approach => "approach: straight down into the first placement",
        LegKind::Pull => "pull: feed the wire through the rollers, then twist",
        LegKind::PickAndPlace => "pick-and-place: lift out, transit, place down",
        LegKind::Retreat => "retreat: straight up out of the rollers",
        LegKind::Regrasp => {
            "regrasp: the machine clamps the wire; open, move to the next grasp, close"
        }
    }
}

/// The URScript program of a plan, or an error for a plan without motions.
pub fn urscript(plan: &Plan, hooks: &ScriptHooks) -> crate::Result<String> {
    hooks.validate().map_err(crate::Error::Invalid)?;
    if plan.status != Status::Planned || plan.motions.is_empty() {
        return Err(crate::Error::Invalid(
            "the plan has no robot motions (no plan was found), so there is no robot program"
                .into(),
        ));
    }
    let arm = crate::robot::Arm::by_name(&plan.cell.robot).ok_or_else(|| {
        crate::Error::Invalid(format!(
            "unknown robot {:?} in the plan's cell",
            plan.cell.robot
        ))
    })?;
    let mut o = String::new();
    let _ = writeln!(o, "# wirebend robot program, format 1 ({})", plan.generator);
    let _ = writeln!(o, "# source: {}", plan.input.source);
    let _ = writeln!(
        o,
        "# Joint targets in rad, speeds in rad/s, accelerations in rad/s², blend radii in m. Every move is a movej to joint positions, so the arm keeps the planned posture."
    );
    let _ = writeln!(
        o,
        "# The bending machine is driven over a text socket (docs/machine-protocol.md); its program is machine.txt."
    );
    let _ = writeln!(o, "def wirebend_program():");
    let _ = writeln!(o, "  def wb_gripper_open():");
    let _ = writeln!(o, "    {}", hooks.gripper_open);
    let _ = writeln!(o, "  end");
    let _ = writeln!(o, "  def wb_gripper_close():");
    let _ = writeln!(o, "    {}", hooks.gripper_close);
    let _ = writeln!(o, "  end");
    let _ = writeln!(o, "  def wb_machine(command):");
    let _ = writeln!(o, "    socket_send_line(command, \"wb_machine\")");
    let _ = writeln!(
        o,
        "    reply = socket_read_line(\"wb_machine\", timeout={:.1})",
        hooks.machine_timeout
    );
    let _ = writeln!(o, "    if str_find(reply, \"DONE\") != 0:");
    let _ = writeln!(
        o,
        "      popup(str_cat(\"bending machine: \", reply), \"wirebend\", error=True, blocking=True)"
    );
    let _ = writeln!(o, "      halt");
    let _ = writeln!(o, "    end");
    let _ = writeln!(o, "  end");
    let _ = writeln!(
        o,
        "  if not socket_open(\"{}\", {}, \"wb_machine\"):",
        hooks.machine_host, hooks.machine_port
    );
    let _ = writeln!(
        o,
        "    popup(\"cannot reach the bending machine at {}:{}\", \"wirebend\", error=True, blocking=True)",
        hooks.machine_host, hooks.machine_port
    );
    let _ = writeln!(o, "    halt");
    let _ = writeln!(o, "  end");
    let _ = writeln!(o, "  wb_machine(\"ZERO\")");
    let first = &plan.motions[0];
    let _ = writeln!(
        o,
        "  # load pose: {:.0} mm above the first placement",
        crate::motion::LIFT * 1e3
    );
    let _ = writeln!(
        o,
        "  movej({}, a={:.3}, v={:.3})",
        joints(&first.q[0]),
        hooks.first_move_acceleration,
        hooks.first_move_speed
    );
    let _ = writeln!(o, "  wb_gripper_open()");
    let grip = plan.grasps.first().map(|g| g.s * 1e3).unwrap_or(0.0);
    let _ = writeln!(
        o,
        "  popup(\"Put the wire in the gripper, its held end {grip:.1} mm from the fingers' centre, then press Continue\", \"wirebend\", blocking=True)"
    );
    let _ = writeln!(o, "  wb_gripper_close()");
    for (m, motion) in plan.motions.iter().enumerate() {
        let _ = writeln!(
            o,
            "  # motion {} of {}: {} ({} waypoints, {:.2} s)",
            m + 1,
            plan.motions.len(),
            kind_text(motion.kind),
            motion.q.len(),
            motion.t.last().copied().unwrap_or(0.0)
        );
        let tcp: Vec<Vec3> = motion.q.iter().map(|q| arm.fk(q).pos).collect();
        let n = motion.q.len();
        let ready = |o: &mut String, k: usize| {
            if let (Some(at), Some(step)) = (motion.punch_ready_at, motion.into_step)
                && at == k
            {
                let _ = writeln!(o, "  wb_machine(\"READY {}\")", step + 1);
            }
        };
        if motion.kind == LegKind::Regrasp {
            let _ = writeln!(o, "  wb_gripper_open()");
        }
        ready(&mut o, 0);
        for k in 1..n {
            let dt = (motion.t[k] - motion.t[k - 1]).max(1e-3);
            let lead = (0..6)
                .map(|i| (motion.q[k][i] - motion.q[k - 1][i]).abs())
                .fold(0.0, f64::max);
            let v = (lead / dt).max(1e-3);
            let a = arm
                .limits
                .acceleration
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min);
            // Blend through waypoints the plan passes at speed; stop at corners and ends.
            let r = if k + 1 < n && !is_corner(&motion.q[k - 1], &motion.q[k], &motion.q[k + 1]) {
                0.4 * tcp[k].distance(tcp[k - 1]).min(tcp[k + 1].distance(tcp[k]))
            } else {
                0.0
            };
            let _ = writeln!(
                o,
                "  movej({}, a={a:.3}, v={v:.4}, r={r:.5})",
                joints(&motion.q[k])
            );
            ready(&mut o, k);
        }
        if motion.kind == LegKind::Regrasp {
            let _ = writeln!(o, "  wb_gripper_close()");
            // The punch lets go of the wire and backs off to its park angle.
            let _ = writeln!(o, "  wb_machine(\"RELEASE {}\")", motion.bends_done);
        }
        if let Some(step) = motion.into_step {
            let s = &plan.sequence[step];
            let b = &plan.bend_set.bends[s.bend];
            let _ = writeln!(
                o,
                "  # bend {} of {}: bend {} ({:.1} deg, {})",
                step + 1,
                plan.sequence.len(),
                s.bend + 1,
                b.angle.to_degrees(),
                s.direction.name()
            );
            let _ = writeln!(o, "  wb_machine(\"STEP {}\")", step + 1);
        }
    }
    let _ = writeln!(
        o,
        "  popup(\"The part is done: hold it, then press Continue to open the gripper\", \"wirebend\", blocking=True)"
    );
    let _ = writeln!(o, "  wb_gripper_open()");
    let _ = writeln!(o, "  wb_machine(\"RETURN\")");
    let _ = writeln!(o, "  socket_close(\"wb_machine\")");
    let _ = writeln!(o, "end");
    Ok(o)
}

#[cfg(test)]
mod hook_tests {
    use super::*;

    #[test]
    fn hooks_cannot_inject_statements() {
        let ok = ScriptHooks::default();
        assert_eq!(ok.validate(), Ok(()));
        let cases = [
            (
                "machine_host = \"1.2.3.4\\\")\\npopup(1)#\"",
                "machine_host",
            ),
            ("machine_host = \"a b\"", "machine_host"),
            (
                "gripper_open = \"rq_open()\\nsocket_send_string(1)\"",
                "gripper_open",
            ),
            ("gripper_close = \"rq_close(); halt\"", "gripper_close"),
            ("gripper_close = \"rq_move(\\\"x\\\")\"", "gripper_close"),
            ("machine_timeout = -1.0", "machine_timeout"),
            ("first_move_speed = 1e300", "first_move_speed"),
            ("machine_port = 0", "machine_port"),
        ];
        for (text, key) in cases {
            let e = ScriptHooks::from_toml(text, "hooks.toml")
                .unwrap_err()
                .to_string();
            assert!(e.contains(key), "{text}: {e}");
        }
        let fine =
            ScriptHooks::from_toml("gripper_close = \"rq_move_and_wait_mm(0.5, 1)\"", "h").unwrap();
        assert_eq!(fine.gripper_close, "rq_move_and_wait_mm(0.5, 1)");
    }
}
