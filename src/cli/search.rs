use super::common::CurveArgs;
use super::simulate::{load_bends, load_machine};
use anyhow::Result;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;
use wirebend::plan::{Step, TaskChecker, pick_and_places, regrasp_then_travel};
use wirebend::search::{Answer, Limits, PrefixTrie, Stats, search, search_all, search_best};
use wirebend::sim::Simulator;

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    pub curve: CurveArgs,
    /// Find the cheapest order: fewest pick-and-place transitions, then least punch travel.
    #[arg(long)]
    pub best: bool,
    /// List up to K distinct feasible orders.
    #[arg(long, value_name = "K")]
    pub all: Option<usize>,
    /// Wall-time limit (s).
    #[arg(long, default_value_t = 60.0)]
    pub time_limit: f64,
    /// Limit on prefixes extended.
    #[arg(long)]
    pub max_nodes: Option<u64>,
    #[arg(long)]
    pub machine: Option<PathBuf>,
}

fn order_text(order: &[usize], steps: &[Step]) -> String {
    order
        .iter()
        .zip(steps)
        .map(|(b, s)| {
            format!(
                "{}{}",
                b + 1,
                if s.direction == wirebend::sim::Direction::Negative {
                    "−"
                } else {
                    "+"
                }
            )
        })
        .collect::<Vec<_>>()
        .join(" ")
}

fn print_stats(s: &Stats) {
    println!(
        "search: {:.2} ms, {} prefixes extended, {} simulations, {} from cached prefix states, {} trie prunes, {} dead-set prunes",
        s.elapsed.as_secs_f64() * 1e3,
        s.nodes,
        s.checks,
        s.cache_hits,
        s.trie_prunes,
        s.dead_set_prunes
    );
    if !s.prunes_by_reason.is_empty() {
        let reasons: Vec<String> = s
            .prunes_by_reason
            .iter()
            .map(|(k, v)| format!("{k} {v}"))
            .collect();
        println!("failed simulations by reason: {}", reasons.join(", "));
    }
}

pub fn run(args: Args) -> Result<ExitCode> {
    let machine = load_machine(&args.machine)?;
    let (set, _) = load_bends(&args.curve, None)?;
    let sim = Simulator::new(machine, set.wire_diameter);
    let checker = TaskChecker::new(&sim, &set);
    let limits = Limits {
        time: Some(Duration::from_secs_f64(args.time_limit.max(0.0))),
        nodes: args.max_nodes,
        cancel: None,
    };
    println!(
        "{} bends; orders are bend numbers with their direction (+/−), free end first tried first",
        set.bends.len()
    );
    if let Some(k) = args.all {
        let many = search_all(&checker, &limits, k);
        for (i, s) in many.solutions.iter().enumerate() {
            println!(
                "{:>3}: {}  ({} pick-and-place)",
                i + 1,
                order_text(&s.order, &s.choices),
                pick_and_places(&s.order)
            );
        }
        println!(
            "{} orders{}",
            many.solutions.len(),
            if many.complete {
                ""
            } else {
                " (limit reached)"
            }
        );
        print_stats(&many.stats);
        return Ok(if many.solutions.is_empty() {
            ExitCode::from(2)
        } else {
            ExitCode::SUCCESS
        });
    }
    if args.best {
        let many = search_best(&checker, &limits, &regrasp_then_travel);
        let Some(best) = many.solutions.last() else {
            println!(
                "no order exists{}",
                if many.complete {
                    ""
                } else {
                    " within the limits"
                }
            );
            print_stats(&many.stats);
            return Ok(ExitCode::from(2));
        };
        let travel: f64 = best.choices.iter().map(|s| s.punch_travel).sum();
        println!(
            "best order: {}  ({} pick-and-place, punch travel {:.1}°){}",
            order_text(&best.order, &best.choices),
            pick_and_places(&best.order),
            travel.to_degrees(),
            if many.complete {
                ", optimal"
            } else {
                ", best within the limits"
            }
        );
        println!("improvements found: {}", many.solutions.len());
        print_stats(&many.stats);
        return Ok(ExitCode::SUCCESS);
    }
    let out = search(&checker, &limits, &mut PrefixTrie::new());
    let code = match &out.answer {
        Answer::Found { order, choices } => {
            println!(
                "first feasible order: {}  ({} pick-and-place)",
                order_text(order, choices),
                pick_and_places(order)
            );
            ExitCode::SUCCESS
        }
        Answer::NoOrder { blocked, examples } => {
            println!("no order exists; what blocked each bend:");
            for (i, (b, e)) in blocked.iter().zip(examples).enumerate() {
                let counts: Vec<String> = b.iter().map(|(k, v)| format!("{k} ×{v}")).collect();
                println!(
                    "  bend {}: {}{}",
                    i + 1,
                    if counts.is_empty() {
                        "never blocked".into()
                    } else {
                        counts.join(", ")
                    },
                    e.as_ref().map_or(String::new(), |r| format!(" — e.g. {r}"))
                );
            }
            ExitCode::from(2)
        }
        Answer::LimitReached => {
            println!("limit reached before an answer");
            ExitCode::from(2)
        }
    };
    print_stats(&out.stats);
    Ok(code)
}
