use super::common::{CurveArgs, SHAPE_CHORD_ERROR, write_file};
use anyhow::{Context, Result, bail};
use serde::Serialize;
use std::path::PathBuf;
use std::process::ExitCode;
use wirebend::bend::{BendSet, forward_chain, with_lift};
use wirebend::geom::Vec3;
use wirebend::geom::deviation;
use wirebend::machine::Machine;
use wirebend::sim::{Direction, Infeasible, MachineStep, Simulator};
use wirebend::wire::WireState;

#[derive(clap::Args)]
pub struct Args {
    /// A desired curve (as for `bendset`) or a bend set JSON written by `bendset --json`.
    #[command(flatten)]
    pub curve: CurveArgs,
    /// Bend order, 1-based, comma-separated (default: free end first, 'n,…,1').
    #[arg(long, value_delimiter = ',')]
    pub order: Option<Vec<usize>>,
    /// Bend direction for every bend; `auto` tries positive, then negative.
    #[arg(long, default_value = "auto", value_parser = ["auto", "positive", "negative"])]
    pub direction: String,
    /// How each bend's rotation is made: `twist` turns the wire about its axis; `lift`
    /// keeps the previous bend's plane and tilts the wire (a helix), wherever the tilt
    /// stays within --max-lift. Lifting shifts the shape slightly; the deviation says how much.
    #[arg(long, default_value = "twist", value_parser = ["twist", "lift"])]
    pub choice: String,
    /// Largest lift the machine's rollers allow (degrees).
    #[arg(long, default_value_t = 10.0)]
    pub max_lift: f64,
    /// Machine description (TOML); defaults to the paper's machine.
    #[arg(long)]
    pub machine: Option<PathBuf>,
    /// Write the per-bend results as JSON (SI units).
    #[arg(long)]
    pub json: Option<PathBuf>,
}

#[derive(Serialize)]
struct StepJson {
    bend: usize,
    ok: bool,
    #[serde(flatten)]
    machine: Option<MachineStep>,
    failure: Option<Vec<Infeasible>>,
}

pub fn load_machine(path: &Option<PathBuf>) -> Result<Machine> {
    match path {
        None => Ok(Machine::default()),
        Some(p) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("cannot read {}", p.display()))?;
            Ok(Machine::from_toml(&text, &p.display().to_string())?)
        }
    }
}

/// The bend set in `path`, if it is a JSON file with a "bends" key (read once).
fn read_bend_set(path: &std::path::Path) -> Result<Option<BendSet>> {
    if !path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("json"))
    {
        return Ok(None);
    }
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    let Ok(value) = serde_json::from_str::<serde_json::Value>(&text) else {
        return Ok(None); // not JSON at all: the curve reader reports it
    };
    if value.get("bends").is_none() {
        return Ok(None);
    }
    let set: BendSet = serde_json::from_value(value)
        .with_context(|| format!("{}: not a valid bend set", path.display()))?;
    set.validate()
        .with_context(|| format!("{}: invalid bend set", path.display()))?;
    Ok(Some(set))
}

/// Makes every bend that can be lifted within `max_lift` by lift, from the held end on
/// (each lift changes the rotation of the bend after it), printing what it did.
fn lift_where_possible(mut set: BendSet, max_lift: f64) -> BendSet {
    for i in 0..set.bends.len() {
        if set.bends[i].rotation == 0.0 {
            continue; // already in the previous plane: nothing to lift
        }
        match with_lift(&set, i, max_lift) {
            Ok(lifted) => {
                println!(
                    "lift: bend {} made in the previous plane, lifted {:.3}° (was rotated {:.3}°), winding {:.3}°",
                    i + 1,
                    lifted.bends[i].lift.to_degrees(),
                    set.bends[i].rotation.to_degrees(),
                    lifted.bends[i].angle.to_degrees()
                );
                set = lifted;
            }
            Err(e) => println!("lift: {e}; twisted instead"),
        }
    }
    set
}

/// The bend set of a curve or bend-set file, with the desired shape to compare the
/// result against, its rotations made by lift where `lift` asks for it.
pub fn load_bends(curve: &CurveArgs, lift: Option<f64>) -> Result<(BendSet, Vec<Vec3>)> {
    let (set, desired) = if let Some(set) = read_bend_set(&curve.curve)? {
        println!(
            "bend set: {} ({} bends)",
            curve.curve.display(),
            set.bends.len()
        );
        let desired = forward_chain(&set).sample_points(SHAPE_CHORD_ERROR);
        (set, desired)
    } else {
        let (c, fc, _) = curve.bend_set()?;
        (fc.built.bend_set, c.points)
    };
    Ok(match lift {
        Some(max) => (lift_where_possible(set, max), desired),
        None => (set, desired),
    })
}

pub fn run(args: Args) -> Result<ExitCode> {
    let machine = load_machine(&args.machine)?;
    let lift = (args.choice == "lift").then(|| args.max_lift.to_radians());
    let (set, desired) = load_bends(&args.curve, lift)?;
    let n = set.bends.len();
    let order: Vec<usize> = match &args.order {
        None => (0..n).rev().collect(),
        Some(o) => {
            let mut seen = vec![false; n];
            for &b in o {
                if b == 0 || b > n {
                    bail!("--order: bend {b} does not exist (bends are 1..{n})");
                }
                if std::mem::replace(&mut seen[b - 1], true) {
                    bail!("--order: bend {b} appears twice");
                }
            }
            if o.len() != n {
                bail!(
                    "--order must list every bend once ({n} bends, {} given)",
                    o.len()
                );
            }
            o.iter().map(|b| b - 1).collect()
        }
    };
    let directions: Vec<Direction> = match args.direction.as_str() {
        "positive" => vec![Direction::Positive],
        "negative" => vec![Direction::Negative],
        _ => Direction::BOTH.to_vec(),
    };
    let sim = Simulator::new(machine, set.wire_diameter);
    let cumulative = set.cumulative_rotations();
    let mut state = WireState::straight(&set);
    let mut steps = Vec::new();
    println!(
        "order: {}",
        order
            .iter()
            .map(|b| (b + 1).to_string())
            .collect::<Vec<_>>()
            .join(",")
    );
    println!(
        "{:>4}  {:>8}  {:>8}  {:>9}  {:>7}  {:>8}  {:>8}  {:>9}  {:>9}",
        "bend", "A [deg]", "s [mm]", "direction", "plate", "punch0", "punch1", "steps0", "steps1"
    );
    let mut failed = false;
    for &i in &order {
        let b = set.bends[i];
        let mut reasons = Vec::new();
        let mut done = None;
        for &d in &directions {
            match sim.apply(&state, &set, i, cumulative[i], d) {
                Ok(o) => {
                    done = Some(o);
                    break;
                }
                Err(r) => reasons.push(r),
            }
        }
        match done {
            Some(o) => {
                let m = o.machine;
                println!(
                    "{:>4}  {:>8.3}  {:>8.3}  {:>9}  {:>7.3}  {:>8.3}  {:>8.3}  {:>9}  {:>9}",
                    i + 1,
                    b.angle.to_degrees(),
                    b.s * 1e3,
                    format!("{:?}", m.direction).to_lowercase(),
                    m.plate_angle.to_degrees(),
                    m.punch_start.to_degrees(),
                    m.punch_end.to_degrees(),
                    m.motor_start_steps,
                    m.motor_end_steps
                );
                steps.push(StepJson {
                    bend: i + 1,
                    ok: true,
                    machine: Some(m),
                    failure: None,
                });
                state = o.state;
            }
            None => {
                println!("{:>4}  infeasible:", i + 1);
                for (d, r) in directions.iter().zip(&reasons) {
                    println!("        {:?}: {r}", d);
                }
                steps.push(StepJson {
                    bend: i + 1,
                    ok: false,
                    machine: None,
                    failure: Some(reasons),
                });
                failed = true;
                break;
            }
        }
    }
    if !failed {
        let shape = state.chain.sample_points(SHAPE_CHORD_ERROR);
        let dev = deviation(&desired, &shape);
        println!(
            "all {n} bends made; final shape vs desired curve: max {:.4} mm, mean {:.4} mm",
            dev.max * 1e3,
            dev.mean * 1e3
        );
    }
    if let Some(path) = &args.json {
        write_file(path, &(serde_json::to_string_pretty(&steps)? + "\n"))?;
        println!("wrote {}", path.display());
    }
    Ok(if failed {
        ExitCode::from(2)
    } else {
        ExitCode::SUCCESS
    })
}
