//! Beyond the first feasible order: up to K distinct orders, or the cheapest order by
//! an additive cost. Both are modes of the one engine (`engine.rs`).

use super::{Checker, Limits, Mode, PrefixTrie, Run, StepCost, run};

/// Up to `k` distinct feasible orders, in free-end-first lexicographic order.
pub fn search_all<K: Checker>(checker: &K, limits: &Limits, k: usize) -> Run<K::Reason, K::Choice> {
    run(checker, limits, Mode::All(k), &mut PrefixTrie::new())
}

/// The cheapest feasible order by `cost`; anytime.
pub fn search_best<K: Checker>(
    checker: &K,
    limits: &Limits,
    cost: StepCost<K::Choice>,
) -> Run<K::Reason, K::Choice> {
    run(checker, limits, Mode::Best(cost), &mut PrefixTrie::new())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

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
