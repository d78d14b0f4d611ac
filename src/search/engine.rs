//! The one depth-first search behind every mode (first, best, all): one budget, one
//! trie of invalid prefixes, one dead-set memo, and the per-bend reasons kept in every
//! mode, so "no order" always says what blocked each bend.

use super::{Answer, Checker, DoneSet, Limits, Mode, PrefixTrie, Progress, Solution, Stats};
use std::collections::{BTreeMap, HashSet};
use std::sync::atomic::Ordering;
use std::time::Instant;

/// Everything a run found.
pub struct Run<R, C> {
    /// `Found` carries the first order (`First`), the cheapest (`Best`) or the first
    /// of those listed (`All`).
    pub answer: Answer<R, C>,
    /// `Best`: each improvement, cheapest last. `All`: every order found, in search
    /// order. `First`: the one order found.
    pub solutions: Vec<Solution<C>>,
    /// The search ran to the end: `Best`'s last solution is optimal, `All` found every
    /// order there is up to K, a `NoOrder` is a proof.
    pub complete: bool,
    pub stats: Stats,
    /// Per bend: how often each reason blocked it, whatever the answer (for a limit
    /// reached too, so a report can say what was in the way so far).
    pub counts: Vec<BTreeMap<&'static str, u64>>,
    /// Sets of done bends from which no order completes: those given to the run and
    /// those it proved.
    pub dead: HashSet<DoneSet>,
}

/// Runs the search in `mode`. Failures found are recorded in `trie` (which may hold
/// failures from outside the search, e.g. the motion level's, from an earlier run).
pub fn run<'a, K: Checker>(
    checker: &'a K,
    limits: &'a Limits,
    mode: Mode<'a, K::Choice>,
    trie: &'a mut PrefixTrie,
) -> Run<K::Reason, K::Choice> {
    run_knowing_dead(checker, limits, mode, trie, HashSet::new())
}

/// As [`run`], starting from sets of done bends already known to be dead ends, for
/// instance proved by a relaxation of `checker` (the task level is one of the plan
/// level: every bend the motion level accepts, the simulator accepted first).
pub fn run_knowing_dead<'a, K: Checker>(
    checker: &'a K,
    limits: &'a Limits,
    mode: Mode<'a, K::Choice>,
    trie: &'a mut PrefixTrie,
    known_dead: HashSet<DoneSet>,
) -> Run<K::Reason, K::Choice> {
    let n = checker.bend_count();
    let mut e = Engine {
        checker,
        limits,
        mode,
        trie,
        start: Instant::now(),
        stats: Stats::default(),
        dead: known_dead,
        blocked: vec![BTreeMap::new(); n],
        examples: vec![None; n],
        solutions: Vec::new(),
        stopped: false,
    };
    // Free end first: the highest index is the bend nearest the free end.
    let candidates: Vec<usize> = (0..n).rev().collect();
    let mut order = Vec::with_capacity(n);
    let mut choices = Vec::with_capacity(n);
    e.dfs(
        &checker.initial(),
        &candidates,
        &DoneSet::with_capacity(n),
        0.0,
        &mut order,
        &mut choices,
    );
    e.stats.elapsed = e.start.elapsed();
    let best = match mode {
        Mode::Best(_) => e.solutions.last(),
        _ => e.solutions.first(),
    };
    let answer = match best {
        Some(s) => Answer::Found {
            order: s.order.clone(),
            choices: s.choices.clone(),
        },
        None if e.stopped => Answer::LimitReached,
        None => Answer::NoOrder {
            blocked: e.blocked.clone(),
            examples: e.examples,
        },
    };
    Run {
        answer,
        solutions: e.solutions,
        complete: !e.stopped,
        stats: e.stats,
        counts: e.blocked,
        dead: e.dead,
    }
}

struct Engine<'a, K: Checker> {
    checker: &'a K,
    limits: &'a Limits,
    mode: Mode<'a, K::Choice>,
    trie: &'a mut PrefixTrie,
    start: Instant,
    stats: Stats,
    /// Sets of done bends from which no order completes (feasibility only, so valid
    /// for any cost).
    dead: HashSet<DoneSet>,
    blocked: Vec<BTreeMap<&'static str, u64>>,
    examples: Vec<Option<K::Reason>>,
    solutions: Vec<Solution<K::Choice>>,
    stopped: bool,
}

/// How a subtree ended.
#[derive(Clone, Copy, Default)]
struct Sub {
    /// A complete order was reached below (or cut by the cost bound, which means one
    /// exists): the prefix is not a dead end.
    completes: bool,
    /// Every failure below depends only on which bends are done.
    set_only: bool,
}

impl<K: Checker> Engine<'_, K> {
    fn enough(&self) -> bool {
        match self.mode {
            Mode::First => !self.solutions.is_empty(),
            Mode::All(k) => self.solutions.len() >= k,
            Mode::Best(_) => false,
        }
    }

    fn out_of_budget(&mut self) -> bool {
        if self.stopped {
            return true;
        }
        let over_nodes = self.limits.nodes.is_some_and(|n| self.stats.nodes >= n);
        let over_time = self.limits.time.is_some_and(|t| self.start.elapsed() >= t);
        let cancelled = self
            .limits
            .cancel
            .as_ref()
            .is_some_and(|c| c.load(Ordering::Relaxed));
        self.stopped = over_nodes || over_time || cancelled;
        if let Some(hook) = &self.limits.progress
            && hook.due()
        {
            (hook.report)(&Progress {
                elapsed: self.start.elapsed(),
                nodes: self.stats.nodes,
                deepest: self.stats.deepest,
                best_cost: self.bound().is_finite().then(|| self.bound()),
            });
        }
        self.stopped
    }

    fn bound(&self) -> f64 {
        match self.mode {
            Mode::Best(_) => self.solutions.last().map_or(f64::INFINITY, |s| s.cost),
            _ => f64::INFINITY,
        }
    }

    /// Extends `order` (state `state`, done set `done`, cost so far `cost`) in
    /// candidate order.
    fn dfs(
        &mut self,
        state: &K::State,
        candidates: &[usize],
        done: &DoneSet,
        cost: f64,
        order: &mut Vec<usize>,
        choices: &mut Vec<K::Choice>,
    ) -> Sub {
        if order.len() == candidates.len() {
            if cost < self.bound() {
                self.solutions.push(super::Solution {
                    order: order.clone(),
                    choices: choices.clone(),
                    cost,
                });
            }
            return Sub {
                completes: true,
                set_only: false,
            };
        }
        let set_memo = self.checker.future_depends_on_set_only();
        let mut sub = Sub {
            completes: false,
            set_only: true,
        };
        for &bend in candidates {
            if done.contains(bend) {
                continue;
            }
            if self.enough() || self.out_of_budget() {
                return Sub {
                    completes: true,
                    set_only: false,
                };
            }
            order.push(bend);
            if self.trie.is_invalid(order) {
                // Recorded earlier, possibly for a reason that depends on the order.
                self.stats.trie_prunes += 1;
                sub.set_only = false;
                order.pop();
                continue;
            }
            let next_done = done.with(bend);
            if self.dead.contains(&next_done) {
                // Another order already reached this set of bends and found no way on.
                self.stats.dead_set_prunes += 1;
                order.pop();
                continue;
            }
            if order.len() > 1 {
                self.stats.cache_hits += 1;
            }
            self.stats.checks += 1;
            match self.checker.check(state, bend) {
                Err(reason) => {
                    sub.set_only &= self.checker.reason_depends_on_set_only(&reason);
                    let kind = K::reason_kind(&reason);
                    *self.stats.prunes_by_reason.entry(kind).or_default() += 1;
                    *self.blocked[bend].entry(kind).or_default() += 1;
                    if self.examples[bend].is_none() {
                        self.examples[bend] = Some(reason);
                    }
                    self.trie.insert(order);
                }
                Ok((next, choice)) => {
                    self.stats.nodes += 1;
                    self.stats.deepest = self.stats.deepest.max(order.len());
                    let step = match self.mode {
                        Mode::Best(c) => c(&order[..order.len() - 1], bend, &choice),
                        _ => 0.0,
                    };
                    let total = cost + step;
                    if total < self.bound() {
                        choices.push(choice);
                        let below = self.dfs(&next, candidates, &next_done, total, order, choices);
                        choices.pop();
                        sub.completes |= below.completes;
                        sub.set_only &= below.set_only;
                    } else {
                        // Feasible but too expensive: not a dead end for other prefixes.
                        sub.completes = true;
                    }
                }
            }
            order.pop();
            if self.enough() {
                return Sub {
                    completes: true,
                    set_only: false,
                };
            }
        }
        if self.stopped || sub.completes {
            return Sub {
                completes: true,
                set_only: false,
            };
        }
        if set_memo || sub.set_only {
            self.dead.insert(done.clone());
        }
        // Every extension of this prefix failed: it is invalid itself.
        if !order.is_empty() {
            self.trie.insert(order);
        }
        sub
    }
}
