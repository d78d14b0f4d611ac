use anyhow::Result;
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use std::process::ExitCode;
use std::time::{Duration, Instant};
use wirebend::bend::forward_chain;
use wirebend::machine::Machine;
use wirebend::plan::document::{HeldEnd, Input, Status, arr};
use wirebend::plan::experiment::experiment_set;
use wirebend::plan::planner::{HoldChoice, Settings, plan, plan_bend_set};
use wirebend::robot::CellFile;
use wirebend::shape::read_curve;
use wirebend::sim::Simulator;

#[derive(clap::Args)]
pub struct PlanArgs {
    /// Random sets per bend count (3..=8).
    #[arg(long, default_value_t = 10)]
    pub sets: usize,
    /// Largest bend angle of the random sets (deg).
    #[arg(long, default_value_t = 90.0)]
    pub max_angle: f64,
    /// Time limit per plan (s).
    #[arg(long, default_value_t = 10.0)]
    pub time_limit: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

const BUNDLED: [&str; 4] = ["square.csv", "pentagon.csv", "polygon3d.csv", "arch.json"];

fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

pub fn run(args: PlanArgs) -> Result<ExitCode> {
    let machine = Machine::default();
    let cell = CellFile::default();
    let settings = Settings {
        time_limit: Duration::from_secs_f64(args.time_limit.max(0.1)),
        hold: HoldChoice::Start,
        seed: args.seed,
        ..Settings::default()
    };
    let quiet = |_: &str| {};
    println!("full plans (search + grasps + motion), release build, one plan at a time\n");
    println!("| shape | bends | status | plan time (ms) | pulls | pick-and-places |");
    println!("|---|---|---|---|---|---|");
    for name in BUNDLED {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("examples")
            .join(name);
        let Ok(curve) = read_curve(&path, None) else {
            println!("| {name} | – | not found | – | – | – |");
            continue;
        };
        let t = Instant::now();
        let p = plan(&curve, &machine, &cell, &settings, &quiet)?;
        println!(
            "| {name} | {} | {:?} | {:.1} | {} | {} |",
            p.bend_set.bends.len(),
            p.status,
            t.elapsed().as_secs_f64() * 1e3,
            p.stats.pulls,
            p.stats.pick_and_places
        );
    }

    let sim = Simulator::new(machine.clone(), settings.wire_diameter);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(args.seed);
    println!(
        "\nrandom sets (θ up to {:.0}°, {} per n, seed {}; limit {:.0} s)\n",
        args.max_angle, args.sets, args.seed, args.time_limit
    );
    println!("| n | planned | no plan | limit | median (ms) | max (ms) |");
    println!("|---|---|---|---|---|---|");
    for n in 3..=8 {
        let (mut planned, mut none, mut limit) = (0, 0, 0);
        let mut times = Vec::new();
        for _ in 0..args.sets {
            let Some(set) = experiment_set(&mut rng, n, args.max_angle.to_radians(), &sim, 50)
            else {
                continue;
            };
            let desired: Vec<[f64; 3]> = forward_chain(&set)
                .sample_points(1e-4)
                .into_iter()
                .map(arr)
                .collect();
            let input = Input {
                source: format!("random set, n = {n}"),
                point_count: desired.len(),
                tolerance: 1e-3,
                fit_error: 0.0,
                held_end: HeldEnd::Start,
                polyline: Vec::new(),
                desired,
            };
            let t = Instant::now();
            let p = plan_bend_set(&set, input, &machine, &cell, &settings, &quiet)?;
            times.push(t.elapsed().as_secs_f64() * 1e3);
            match p.status {
                Status::Planned => planned += 1,
                Status::NoPlan => none += 1,
                Status::LimitReached => limit += 1,
            }
        }
        let max = times.iter().copied().fold(0.0, f64::max);
        println!(
            "| {n} | {planned} | {none} | {limit} | {:.1} | {max:.1} |",
            median(&mut times)
        );
    }
    Ok(ExitCode::SUCCESS)
}
