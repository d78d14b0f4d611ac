use super::{joint_distance, lerp};
use crate::robot::Joints;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::HashSet;
use std::time::{Duration, Instant};

#[derive(Clone, Debug)]
pub struct RrtConfig {
    pub seed: u64,
    /// Largest joint step of one tree extension (rad).
    pub step: f64,
    /// Largest distance (m) any robot or wire point may move between two checks of an
    /// edge; with `reach` (m), the farthest such point from any joint axis, it bounds
    /// the joint step between checks by `resolution / reach` (a point at distance ρ
    /// from an axis moves at most ρ·Δq).
    pub resolution: f64,
    /// Per joint, how far (m) a radian of it moves the farthest point it is taken to
    /// move: an edge is checked every `resolution` of Σ reachᵢ|Δqᵢ|.
    pub reach: Joints,
    pub max_iterations: usize,
    pub time: Duration,
    pub lower: Joints,
    pub upper: Joints,
}

#[derive(Clone, Debug, PartialEq)]
pub enum MotionFailure {
    StartInvalid,
    NoValidGoal,
    /// The budget ran out (iterations, time) without connecting the trees.
    Budget {
        iterations: usize,
    },
}

/// Number of equal steps that keep every point's motion on the edge a–b under the
/// configured resolution.
pub fn edge_steps(a: &Joints, b: &Joints, cfg: &RrtConfig) -> usize {
    // Summing the joints' contributions bounds the motion of a point moved by all of them.
    let travel: f64 = (0..6).map(|i| cfg.reach[i] * (a[i] - b[i]).abs()).sum();
    ((travel / cfg.resolution).ceil() as usize).max(1)
}

/// The collision oracle of RRT-Connect and shortcutting: `None` when `q` is in
/// contact, else how many samples of `step` (an edge's joint change per check point)
/// either way from `q` are certainly free too. 0 claims nothing more and is always
/// safe; a point alone is asked with a zero step.
pub trait FreeSpace {
    fn free(&self, q: &Joints, step: &Joints) -> Option<f64>;
}

impl<F: Fn(&Joints, &Joints) -> Option<f64>> FreeSpace for F {
    fn free(&self, q: &Joints, step: &Joints) -> Option<f64> {
        self(q, step)
    }
}

/// An oracle that knows points only: every check point of an edge is asked.
pub fn pointwise(valid: impl Fn(&Joints) -> bool) -> impl Fn(&Joints, &Joints) -> Option<f64> {
    move |q, _| valid(q).then_some(0.0)
}

/// The whole samples a `FreeSpace` answer of `free` proves, at most `most`. A bound
/// that is not a number proves nothing (`f64::min` would read it as all of them).
pub fn samples_proven(free: f64, most: usize) -> usize {
    if free.is_nan() {
        0
    } else {
        free.floor().min(most as f64) as usize
    }
}

fn point_free(space: &impl FreeSpace, q: &Joints) -> bool {
    space.free(q, &[0.0; 6]).is_some()
}

/// Whether every check point of the edge (`edge_steps` of them after `a`, which is
/// known free) is free. The end first, then the middles of what is left unproven,
/// coarse to fine, each free point proving its neighbours within the oracle's reach
/// free too: a blocked edge is usually found after a few checks, and a free one in
/// open space costs a few rather than one per check point. Which points are free does
/// not depend on the order, so neither does the answer.
fn edge_valid(a: &Joints, b: &Joints, cfg: &RrtConfig, space: &impl FreeSpace) -> bool {
    let n = edge_steps(a, b, cfg);
    let step: Joints = std::array::from_fn(|i| (b[i] - a[i]) / n as f64);
    let covered = |free: f64| samples_proven(free, n);
    let Some(end) = space.free(b, &step) else {
        return false;
    };
    let mut open = std::collections::VecDeque::new();
    // Check points 1..n − 1, those the end proves free left out.
    if let Some(hi) = (n - 1).checked_sub(covered(end))
        && hi >= 1
    {
        open.push_back((1, hi));
    }
    while let Some((lo, hi)) = open.pop_front() {
        let mid = lo + (hi - lo) / 2;
        let Some(free) = space.free(&lerp(a, b, mid as f64 / n as f64), &step) else {
            return false;
        };
        let r = covered(free);
        if mid > lo + r {
            open.push_back((lo, mid - r - 1));
        }
        if mid + r < hi {
            open.push_back((mid + r + 1, hi));
        }
    }
    true
}

struct Tree {
    nodes: Vec<Joints>,
    parent: Vec<usize>,
}

impl Tree {
    fn new(root: Joints) -> Self {
        Tree {
            nodes: vec![root],
            parent: vec![usize::MAX],
        }
    }
    fn nearest(&self, q: &Joints) -> usize {
        let mut best = (f64::INFINITY, 0);
        for (i, n) in self.nodes.iter().enumerate() {
            let d: f64 = (0..6).map(|k| (n[k] - q[k]).powi(2)).sum();
            if d < best.0 {
                best = (d, i);
            }
        }
        best.1
    }
    fn path_to_root(&self, mut i: usize) -> Vec<Joints> {
        let mut out = Vec::new();
        while i != usize::MAX {
            out.push(self.nodes[i]);
            i = self.parent[i];
        }
        out
    }
}

enum Extend {
    Trapped,
    Advanced(usize),
    Reached(usize),
}

fn extend(tree: &mut Tree, target: &Joints, cfg: &RrtConfig, space: &impl FreeSpace) -> Extend {
    let near = tree.nearest(target);
    let from = tree.nodes[near];
    let d = joint_distance(&from, target);
    let (to, reached) = if d <= cfg.step {
        (*target, true)
    } else {
        (lerp(&from, target, cfg.step / d), false)
    };
    if !edge_valid(&from, &to, cfg, space) {
        return Extend::Trapped;
    }
    tree.nodes.push(to);
    tree.parent.push(near);
    let id = tree.nodes.len() - 1;
    if reached {
        Extend::Reached(id)
    } else {
        Extend::Advanced(id)
    }
}

/// RRT-Connect from `start` to any of `goals` (e.g. every IK branch of the target),
/// `space` deciding collision-freedom. Seeded: the same inputs give the same path.
pub fn rrt_connect(
    start: &Joints,
    goals: &[Joints],
    cfg: &RrtConfig,
    space: impl FreeSpace,
) -> Result<Vec<Joints>, MotionFailure> {
    if !point_free(&space, start) {
        return Err(MotionFailure::StartInvalid);
    }
    let goals: Vec<Joints> = goals
        .iter()
        .copied()
        .filter(|g| point_free(&space, g))
        .collect();
    if goals.is_empty() {
        return Err(MotionFailure::NoValidGoal);
    }
    for g in &goals {
        if edge_valid(start, g, cfg, &space) {
            return Ok(vec![*start, *g]);
        }
    }
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(cfg.seed);
    let begin = Instant::now();
    let mut a = Tree::new(*start);
    // The goal tree starts from every valid goal: connecting to any of them will do.
    let mut b = Tree {
        nodes: goals.clone(),
        parent: vec![usize::MAX; goals.len()],
    };
    let mut a_is_start = true;
    for it in 0..cfg.max_iterations {
        if begin.elapsed() > cfg.time {
            return Err(MotionFailure::Budget { iterations: it });
        }
        let sample: Joints = std::array::from_fn(|i| rng.random_range(cfg.lower[i]..=cfg.upper[i]));
        let new = match extend(&mut a, &sample, cfg, &space) {
            Extend::Trapped => None,
            Extend::Advanced(i) | Extend::Reached(i) => Some(i),
        };
        if let Some(new) = new {
            let target = a.nodes[new];
            // Connect: extend the other tree toward the new node until blocked.
            loop {
                match extend(&mut b, &target, cfg, &space) {
                    Extend::Trapped => break,
                    Extend::Advanced(_) => continue,
                    Extend::Reached(j) => {
                        let mut from_a = a.path_to_root(new);
                        from_a.reverse();
                        let to_b = b.path_to_root(j);
                        let mut path = from_a;
                        path.extend(to_b.into_iter().skip(1));
                        if !a_is_start {
                            path.reverse();
                        }
                        tracing::debug!(
                            iterations = it + 1,
                            budget = cfg.max_iterations,
                            "rrt connected"
                        );
                        return Ok(path);
                    }
                }
            }
        }
        std::mem::swap(&mut a, &mut b);
        a_is_start = !a_is_start;
    }
    Err(MotionFailure::Budget {
        iterations: cfg.max_iterations,
    })
}

/// Shortens a path by replacing stretches with straight joint-space edges where those
/// are valid; seeded, `rounds` random attempts.
pub fn shortcut(
    path: &[Joints],
    cfg: &RrtConfig,
    rounds: usize,
    space: impl FreeSpace,
) -> Vec<Joints> {
    let mut p = path.to_vec();
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(cfg.seed ^ 0x5eed);
    // A short path draws the same pair again and again: a pair's edge is tested once
    // (the answer is the same each time, so the path comes out the same).
    let mut blocked: HashSet<(JointBits, JointBits)> = HashSet::new();
    for _ in 0..rounds {
        if p.len() < 3 {
            break;
        }
        let i = rng.random_range(0..p.len() - 2);
        let j = rng.random_range(i + 2..p.len());
        let pair = (bits(&p[i]), bits(&p[j]));
        if blocked.contains(&pair) {
            continue;
        }
        if edge_valid(&p[i], &p[j], cfg, &space) {
            p.drain(i + 1..j);
        } else {
            blocked.insert(pair);
        }
    }
    p
}

/// A posture's exact bits, to recognise a waypoint.
type JointBits = [u64; 6];

fn bits(q: &Joints) -> JointBits {
    q.map(f64::to_bits)
}

#[cfg(test)]
mod tests {
    use super::*;

    use std::cell::RefCell;

    /// A unit reach in the box ±1 rad: edges checked every `resolution` rad of Σ|Δqᵢ|.
    fn unit_cfg(seed: u64, resolution: f64) -> RrtConfig {
        RrtConfig {
            seed,
            step: 1.0,
            resolution,
            reach: [1.0; 6],
            max_iterations: 1,
            time: Duration::from_secs(1),
            lower: [-1.0; 6],
            upper: [1.0; 6],
        }
    }

    #[test]
    fn a_blocked_shortcut_is_tested_once() {
        let cfg = unit_cfg(3, 1e-2);
        // Around a wall at x = 0.5 for |y| < 0.5: the corner cannot be cut.
        let path = [
            [0.0; 6],
            [0.0, 0.6, 0.0, 0.0, 0.0, 0.0],
            [1.0, 0.6, 0.0, 0.0, 0.0, 0.0],
        ];
        let calls = std::cell::Cell::new(0);
        let valid = |q: &Joints| {
            calls.set(calls.get() + 1);
            !((q[0] - 0.5).abs() < 0.05 && q[1].abs() < 0.5)
        };
        let out = shortcut(&path, &cfg, 60, pointwise(valid));
        assert_eq!(out, path.to_vec());
        // One test of the corner's edge in 60 draws of it: its end, then bisection until
        // the wall (8 checks; testing each draw would take 480).
        assert!(calls.get() <= 20, "{} checks", calls.get());
    }

    #[test]
    fn edges_visit_every_check_point_once() {
        let cfg = unit_cfg(0, 1e-3);
        let a = [0.0; 6];
        let b = [0.013, 0.0, 0.0, 0.0, 0.0, 0.0];
        let seen = RefCell::new(Vec::new());
        assert!(edge_valid(
            &a,
            &b,
            &cfg,
            &pointwise(|q: &Joints| {
                seen.borrow_mut().push((q[0] * 1e3).round() as i64);
                true
            })
        ));
        let mut s = seen.into_inner();
        s.sort();
        assert_eq!(s, (1..=13).collect::<Vec<_>>());
    }

    /// A wall at |q₀ − 0.5| < 0.05 and an oracle that knows its distance: an edge
    /// through the wall is blocked, one beside it is free after a handful of checks
    /// instead of one per check point, as asking every point says.
    #[test]
    fn free_points_prove_their_neighbours_free() {
        let cfg = unit_cfg(0, 1e-3);
        let calls = std::cell::Cell::new(0);
        let wall = |q: &Joints| (q[0] - 0.5).abs() - 0.05;
        let space = |q: &Joints, step: &Joints| {
            calls.set(calls.get() + 1);
            let gap = wall(q);
            (gap > 0.0).then(|| gap / step[0].abs().max(1e-300))
        };
        let through = [1.0, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert!(!edge_valid(&[0.0; 6], &through, &cfg, &space));
        calls.set(0);
        let beside = [0.44, 0.0, 0.0, 0.0, 0.0, 0.0];
        assert!(edge_valid(&[0.0; 6], &beside, &cfg, &space));
        assert!(
            calls.get() < 20,
            "{} checks of {} check points",
            calls.get(),
            edge_steps(&[0.0; 6], &beside, &cfg)
        );
        // An oracle whose bound is not a number proves nothing: every point is asked.
        calls.set(0);
        let unknown = |q: &Joints, _: &Joints| {
            calls.set(calls.get() + 1);
            (wall(q) > 0.0).then_some(f64::NAN)
        };
        assert!(!edge_valid(&[0.0; 6], &through, &cfg, &unknown));
        calls.set(0);
        assert!(edge_valid(&[0.0; 6], &beside, &cfg, &unknown));
        assert_eq!(calls.get(), 440);
        // Both answers agree with asking every check point.
        let points = pointwise(|q: &Joints| {
            calls.set(calls.get() + 1);
            wall(q) > 0.0
        });
        assert!(!edge_valid(&[0.0; 6], &through, &cfg, &points));
        calls.set(0);
        assert!(edge_valid(&[0.0; 6], &beside, &cfg, &points));
        assert_eq!(calls.get(), 440);
    }
}
