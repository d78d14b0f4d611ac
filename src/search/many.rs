//! Beyond the first feasible order: up to K distinct orders, or the cheapest order by
//! an additive cost (anytime branch and bound: every improvement is kept, so a limit
//! returns the best found so far).

use super::{Checker, Limits, PrefixTrie, Stats};
use std::collections::HashSet;
use std::time::Instant;

#[derive(Clone, Debug, PartialEq)]
pub struct Solution<C> {
    pub order: Vec<usize>,
    pub choices: Vec<C>,
    pub cost: f64,
}

/// The cost of making `next` (with `choice`) after the bends in `done_order`; costs add
/// up along an order and are never negative.
pub type StepCost<'a, C> = &'a dyn Fn(&[usize], usize, &C) -> f64;

pub struct Many<C> {
    /// Solutions found: for `best`, each better than the last (cheapest last); for
    /// `all`, in search order.
    pub solutions: Vec<Solution<C>>,
    /// True when the search ran to the end (so `best`'s last solution is optimal and
    /// `all` found every order there is, up to K).
    pub complete: bool,
    pub stats: Stats,
}

/// Up to `k` distinct feasible orders, in free-end-first lexicographic order.
pub fn search_all<K: Checker>(checker: &K, limits: &Limits, k: usize) -> Many<K::Choice> {
    run(checker, limits, Mode::All(k), None)
}

/// The cheapest feasible order by `cost`; anytime.
pub fn search_best<K: Checker>(
    checker: &K,
    limits: &Limits,
    cost: StepCost<K::Choice>,
) -> Many<K::Choice> {
    run(checker, limits, Mode::Best, Some(cost))
}

#[derive(Clone, Copy)]
enum Mode {
    All(usize),
    Best,
}

struct State<'a, K: Checker> {
    checker: &'a K,
    limits: &'a Limits,
    cost: Option<StepCost<'a, K::Choice>>,
    mode: Mode,
    start: Instant,
    stats: Stats,
    trie: PrefixTrie,
    /// Sets from which no order completes (feasibility only, so valid for any cost).
    dead: HashSet<u64>,
    solutions: Vec<Solution<K::Choice>>,
    stopped: bool,
}

fn run<'a, K: Checker>(
    checker: &'a K,
    limits: &'a Limits,
    mode: Mode,
    cost: Option<StepCost<'a, K::Choice>>,
) -> Many<K::Choice> {
    let mut s = State {
        checker,
        limits,
        cost,
        mode,
        start: Instant::now(),
        stats: Stats::default(),
        trie: PrefixTrie::new(),
        dead: HashSet::new(),
        solutions: Vec::new(),
        stopped: false,
    };
    let n = checker.bend_count();
    let candidates: Vec<usize> = (0..n).rev().collect();
    let mut order = Vec::new();
    let mut choices = Vec::new();
    s.dfs(
        &checker.initial(),
        &candidates,
        0,
        0.0,
        &mut order,
        &mut choices,
    );
    s.stats.elapsed = s.start.elapsed();
    Many {
        complete: !s.stopped,
        solutions: s.solutions,
        stats: s.stats,
    }
}

impl<K: Checker> State<'_, K> {
    fn done_enough(&self) -> bool {
        matches!(self.mode, Mode::All(k) if self.solutions.len() >= k)
    }

    fn out_of_budget(&mut self) -> bool {
        let over_nodes = self.limits.nodes.is_some_and(|n| self.stats.nodes >= n);
        let over_time = self.limits.time.is_some_and(|t| self.start.elapsed() >= t);
        let cancelled = self
            .limits
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(std::sync::atomic::Ordering::Relaxed));
        self.stopped |= over_nodes || over_time || cancelled;
        self.stopped
    }

    fn bound(&self) -> f64 {
        match self.mode {
            Mode::Best => self.solutions.last().map_or(f64::INFINITY, |s| s.cost),
            Mode::All(_) => f64::INFINITY,
        }
    }

    /// Returns whether any complete order was reached below this prefix.
    fn dfs(
        &mut self,
        state: &K::State,
        candidates: &[usize],
        done: u64,
        cost: f64,
        order: &mut Vec<usize>,
        choices: &mut Vec<K::Choice>,
    ) -> bool {
        if order.len() == candidates.len() {
            if cost < self.bound() {
                self.solutions.push(Solution {
                    order: order.clone(),
                    choices: choices.clone(),
                    cost,
                });
            }
            return true;
        }
        let set_memo = self.checker.future_depends_on_set_only();
        let mut completed = false;
        for &bend in candidates {
            if done & (1 << bend) != 0 {
                continue;
            }
            if self.done_enough() || self.out_of_budget() {
                return completed;
            }
            if set_memo && self.dead.contains(&(done | 1 << bend)) {
                self.stats.dead_set_prunes += 1;
                continue;
            }
            order.push(bend);
            if self.trie.is_invalid(order) {
                self.stats.trie_prunes += 1;
                order.pop();
                continue;
            }
            self.stats.checks += 1;
            if order.len() > 1 {
                self.stats.cache_hits += 1;
            }
            match self.checker.check(state, bend) {
                Err(reason) => {
                    *self
                        .stats
                        .prunes_by_reason
                        .entry(K::reason_kind(&reason))
                        .or_default() += 1;
                    self.trie.insert(order);
                }
                Ok((next, choice)) => {
                    self.stats.nodes += 1;
                    let step = self
                        .cost
                        .map_or(0.0, |c| c(&order[..order.len() - 1], bend, &choice));
                    let total = cost + step;
                    // Branch and bound: costs only grow along an order.
                    if total < self.bound() || matches!(self.mode, Mode::All(_)) {
                        choices.push(choice);
                        let sub =
                            self.dfs(&next, candidates, done | 1 << bend, total, order, choices);
                        completed |= sub;
                        choices.pop();
                        if !sub && !self.stopped && set_memo {
                            self.dead.insert(done | 1 << bend);
                        }
                    } else {
                        // Feasible but too expensive: not a dead end for other prefixes.
                        completed = true;
                    }
                }
            }
            order.pop();
        }
        completed
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every order is feasible; a step costs 1 unless the next bend has a lower index
    /// than all done so far (the planner's "pull" rule): only the descending order is free.
    struct Free(usize);
    impl Checker for Free {
        type State = ();
        type Reason = ();
        type Choice = ();
        fn bend_count(&self) -> usize {
            self.0
        }
        fn initial(&self) {}
        fn check(&self, _: &(), _: usize) -> Result<((), ()), ()> {
            Ok(((), ()))
        }
        fn reason_kind(_: &()) -> &'static str {
            ""
        }
        fn future_depends_on_set_only(&self) -> bool {
            true
        }
    }

    fn regrasps(done: &[usize], next: usize, _: &()) -> f64 {
        if done.iter().all(|&d| next < d) {
            0.0
        } else {
            1.0
        }
    }

    #[test]
    fn all_returns_distinct_orders_and_best_the_cheapest() {
        let p = Free(4);
        let all = search_all(&p, &Limits::default(), 100);
        assert_eq!(all.solutions.len(), 24);
        assert!(all.complete);
        let distinct: HashSet<Vec<usize>> = all.solutions.iter().map(|s| s.order.clone()).collect();
        assert_eq!(distinct.len(), 24);
        let first3 = search_all(&p, &Limits::default(), 3);
        assert_eq!(first3.solutions.len(), 3);
        assert_eq!(first3.solutions[0].order, vec![3, 2, 1, 0]);

        // Starting from the free end is optimal (cost 0).
        let best = search_best(&p, &Limits::default(), &regrasps);
        assert!(best.complete);
        let last = best.solutions.last().unwrap();
        assert_eq!((last.cost, last.order.clone()), (0.0, vec![3, 2, 1, 0]));
        // Forbid starting with bend 3: every order then needs one regrasp, and the best
        // search proves it by brute comparison.
        let b = search_best(&NotFirst(4), &Limits::default(), &regrasps);
        let cheapest = b.solutions.last().unwrap();
        assert_eq!(cheapest.cost, 1.0);
        let every = search_all(&NotFirst(4), &Limits::default(), 1000);
        let brute_min = every
            .solutions
            .iter()
            .map(|s| {
                (0..s.order.len())
                    .map(|i| regrasps(&s.order[..i], s.order[i], &()))
                    .sum::<f64>()
            })
            .fold(f64::INFINITY, f64::min);
        assert_eq!(brute_min, cheapest.cost);
        assert_eq!(every.solutions.len(), 18);
    }

    /// All orders feasible except those starting with the last bend.
    struct NotFirst(usize);
    impl Checker for NotFirst {
        type State = bool;
        type Reason = ();
        type Choice = ();
        fn bend_count(&self) -> usize {
            self.0
        }
        fn initial(&self) -> bool {
            false
        }
        fn check(&self, started: &bool, b: usize) -> Result<(bool, ()), ()> {
            if !started && b == self.0 - 1 {
                Err(())
            } else {
                Ok((true, ()))
            }
        }
        fn reason_kind(_: &()) -> &'static str {
            "first"
        }
        fn future_depends_on_set_only(&self) -> bool {
            false
        }
    }
}
