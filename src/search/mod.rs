//! The bend-order search (paper §IV-A, Algorithm 1), generic over a checker: depth-first
//! and lexicographic from the free-end-first order, with every prefix's state kept on
//! the stack so no candidate is re-simulated from the straight wire, a trie of invalid
//! prefixes that also takes failures found outside the search (motion level), and a
//! memo of dead ends keyed by what the checker says determines the future.

mod many;
mod trie;

pub use many::{Many, Solution, StepCost, search_all, search_best};
pub use trie::PrefixTrie;

use std::collections::{BTreeMap, HashSet};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// What decides whether a bend can be made next.
pub trait Checker {
    type State: Clone;
    type Reason: Clone + std::fmt::Debug;
    /// A choice made with a bend (e.g. its direction); echoed in the answer.
    type Choice: Copy + std::fmt::Debug;

    fn bend_count(&self) -> usize;
    /// The state before any bend.
    fn initial(&self) -> Self::State;
    /// Makes `bend` next from `state`.
    fn check(
        &self,
        state: &Self::State,
        bend: usize,
    ) -> Result<(Self::State, Self::Choice), Self::Reason>;
    /// A short label of a reason, for counting.
    fn reason_kind(reason: &Self::Reason) -> &'static str;
    /// Whether feasibility from here on depends only on *which* bends are done (true for
    /// the kinematic simulator: the wire's shape does not depend on the order). When
    /// true, a set of bends found to be a dead end is never explored again.
    fn future_depends_on_set_only(&self) -> bool;
    /// Whether this failure would happen after any order of the same bends (it depends
    /// only on which bends are done). A subtree that fails only for such reasons makes
    /// its set of done bends a dead end for every order, even when other reasons (say,
    /// the robot's motion) depend on the order.
    fn reason_depends_on_set_only(&self, _reason: &Self::Reason) -> bool {
        self.future_depends_on_set_only()
    }
}

#[derive(Clone, Debug, Default)]
pub struct Limits {
    pub time: Option<Duration>,
    pub nodes: Option<u64>,
    pub cancel: Option<Arc<AtomicBool>>,
}

#[derive(Clone, Debug, Default, PartialEq)]
pub struct Stats {
    /// Prefixes extended (a node is a prefix whose state was computed).
    pub nodes: u64,
    /// Calls to the checker.
    pub checks: u64,
    /// Children that started from a stored prefix state instead of the straight wire.
    pub cache_hits: u64,
    /// Candidates skipped because the trie holds an invalid prefix of theirs.
    pub trie_prunes: u64,
    /// Subtrees skipped because their set of done bends was already a dead end.
    pub dead_set_prunes: u64,
    /// Failed checks by reason kind.
    pub prunes_by_reason: BTreeMap<&'static str, u64>,
    pub elapsed: Duration,
}

/// The search's answer.
#[derive(Clone, Debug)]
pub enum Answer<R, C> {
    /// A feasible order (bend indices) with each bend's choice.
    Found { order: Vec<usize>, choices: Vec<C> },
    /// Every order fails: for each bend, how often each reason blocked it.
    NoOrder {
        blocked: Vec<BTreeMap<&'static str, u64>>,
        examples: Vec<Option<R>>,
    },
    /// A limit stopped the search first.
    LimitReached,
}

pub struct Outcome<R, C> {
    pub answer: Answer<R, C>,
    pub stats: Stats,
}

/// Depth-first search for a feasible bend order.
pub fn search<K: Checker>(
    checker: &K,
    limits: &Limits,
    trie: &mut PrefixTrie,
) -> Outcome<K::Reason, K::Choice> {
    let n = checker.bend_count();
    let mut s = Search {
        checker,
        limits,
        trie,
        start: Instant::now(),
        stats: Stats::default(),
        dead: HashSet::new(),
        blocked: vec![BTreeMap::new(); n],
        examples: vec![None; n],
        stopped: false,
    };
    // Free end first: the highest index is the bend nearest the free end.
    let candidates: Vec<usize> = (0..n).rev().collect();
    let mut order = Vec::with_capacity(n);
    let mut choices = Vec::with_capacity(n);
    let (found, _) = s.dfs(
        &checker.initial(),
        &candidates,
        0u64,
        &mut order,
        &mut choices,
    );
    s.stats.elapsed = s.start.elapsed();
    let answer = if found {
        Answer::Found { order, choices }
    } else if s.stopped {
        Answer::LimitReached
    } else {
        Answer::NoOrder {
            blocked: s.blocked,
            examples: s.examples,
        }
    };
    Outcome {
        answer,
        stats: s.stats,
    }
}

struct Search<'a, K: Checker> {
    checker: &'a K,
    limits: &'a Limits,
    trie: &'a mut PrefixTrie,
    start: Instant,
    stats: Stats,
    dead: HashSet<u64>,
    blocked: Vec<BTreeMap<&'static str, u64>>,
    examples: Vec<Option<K::Reason>>,
    stopped: bool,
}

impl<K: Checker> Search<'_, K> {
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
        self.stopped
    }

    /// Extends `order` (whose state is `state`, done set `done`) in candidate order.
    /// Returns whether an order was found, and whether this subtree failed for set-only
    /// reasons alone (then `done` is dead for every order).
    fn dfs(
        &mut self,
        state: &K::State,
        candidates: &[usize],
        done: u64,
        order: &mut Vec<usize>,
        choices: &mut Vec<K::Choice>,
    ) -> (bool, bool) {
        if order.len() == candidates.len() {
            return (true, false);
        }
        let set_memo = self.checker.future_depends_on_set_only();
        let mut pure = true;
        for &bend in candidates {
            if done & (1 << bend) != 0 {
                continue;
            }
            if self.out_of_budget() {
                return (false, false);
            }
            order.push(bend);
            if self.trie.is_invalid(order) {
                // Recorded earlier, possibly for a reason that depends on the order.
                self.stats.trie_prunes += 1;
                pure = false;
                order.pop();
                continue;
            }
            if self.dead.contains(&(done | 1 << bend)) {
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
                    pure &= self.checker.reason_depends_on_set_only(&reason);
                    let kind = K::reason_kind(&reason);
                    *self.stats.prunes_by_reason.entry(kind).or_default() += 1;
                    *self.blocked[bend].entry(kind).or_default() += 1;
                    if self.examples[bend].is_none() {
                        self.examples[bend] = Some(reason);
                    }
                    self.trie.insert(order);
                    order.pop();
                }
                Ok((next, choice)) => {
                    self.stats.nodes += 1;
                    choices.push(choice);
                    let (found, sub_pure) =
                        self.dfs(&next, candidates, done | (1 << bend), order, choices);
                    if found {
                        return (true, false);
                    }
                    pure &= sub_pure;
                    choices.pop();
                    order.pop();
                }
            }
        }
        if self.stopped {
            return (false, false);
        }
        if set_memo || pure {
            self.dead.insert(done);
        }
        // Every extension of this prefix failed: it is invalid itself.
        if !order.is_empty() {
            self.trie.insert(order);
        }
        (false, pure)
    }
}

/// Tries every order from the straight state, without pruning or caching: the
/// reference the search is measured against. Returns the first feasible order found
/// (lexicographic in free-end-first order) and the number of checker calls.
pub fn brute_force<K: Checker>(checker: &K) -> (Option<Vec<usize>>, u64) {
    let n = checker.bend_count();
    let mut order: Vec<usize> = (0..n).rev().collect();
    let mut checks = 0u64;
    loop {
        let mut state = checker.initial();
        let mut ok = true;
        for &b in &order {
            checks += 1;
            match checker.check(&state, b) {
                Ok((next, _)) => state = next,
                Err(_) => {
                    ok = false;
                    break;
                }
            }
        }
        if ok {
            return (Some(order), checks);
        }
        if !next_permutation_desc(&mut order) {
            return (None, checks);
        }
    }
}

/// The next order in lexicographic order of the free-end-first ranking (descending
/// indices first); false after the last.
fn next_permutation_desc(v: &mut [usize]) -> bool {
    // Rank r = n-1-i turns "descending first" into ordinary lexicographic order.
    let n = v.len();
    let mut r: Vec<usize> = v.iter().map(|&i| n - 1 - i).collect();
    let Some(i) = (0..n.saturating_sub(1)).rev().find(|&i| r[i] < r[i + 1]) else {
        return false;
    };
    let j = (i + 1..n)
        .rev()
        .find(|&j| r[j] > r[i])
        .expect("a larger element exists");
    r.swap(i, j);
    r[i + 1..].reverse();
    for (x, ri) in v.iter_mut().zip(r) {
        *x = n - 1 - ri;
    }
    true
}

#[cfg(test)]
mod tests;
