use super::*;
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::time::Instant;

#[test]
fn a_shorter_prefix_is_recorded_even_when_its_node_has_children() {
    let mut t = PrefixTrie::new();
    t.insert(&[0, 1, 2]);
    assert!(!t.is_invalid(&[0, 1, 3]));
    t.insert(&[0, 1]);
    assert!(t.is_invalid(&[0, 1, 3]), "the authors' trie missed this");
    assert!(t.is_invalid(&[0, 1]));
    assert!(!t.is_invalid(&[0, 2]));
    // A longer insert under an invalid prefix changes nothing.
    t.insert(&[0, 1, 4, 5]);
    assert!(t.is_invalid(&[0, 1, 7]));
}

#[test]
fn an_exhausted_prefix_covers_its_whole_subtree() {
    let mut t = PrefixTrie::new();
    t.insert(&[2]);
    for rest in [[2usize, 0], [2, 1], [2, 3]] {
        assert!(t.is_invalid(&rest));
    }
    assert!(!t.is_invalid(&[1, 2]));
    assert_eq!(t.len(), 1);
}

/// A checker over abstract bends: bend `i` can be made only after every bend in
/// `after[i]`, and never directly after bend `forbid_after[i]`.
struct Precedence {
    after: Vec<u64>,
    forbid_after: Vec<Option<usize>>,
    set_only: bool,
}

impl Checker for Precedence {
    type State = (u64, Option<usize>);
    type Reason = &'static str;
    type Choice = ();
    fn bend_count(&self) -> usize {
        self.after.len()
    }
    fn initial(&self) -> Self::State {
        (0, None)
    }
    fn check(&self, state: &Self::State, bend: usize) -> Result<(Self::State, ()), &'static str> {
        if self.after[bend] & !state.0 != 0 {
            return Err("too early");
        }
        if state.1.is_some() && self.forbid_after[bend] == state.1 {
            return Err("bad neighbour");
        }
        Ok(((state.0 | 1 << bend, Some(bend)), ()))
    }
    fn reason_kind(r: &&'static str) -> &'static str {
        r
    }
    fn future_depends_on_set_only(&self) -> bool {
        self.set_only
    }
    /// "Too early" depends only on the bends done, "bad neighbour" on the order: the
    /// mixed case the planner's checker is.
    fn reason_depends_on_set_only(&self, r: &&'static str) -> bool {
        self.set_only || *r == "too early"
    }
}

fn random_precedence(rng: &mut Xoshiro256PlusPlus, n: usize, neighbours: bool) -> Precedence {
    let after = (0..n)
        .map(|i| {
            (0..n)
                .filter(|&j| j != i && rng.random_bool(0.15))
                .fold(0u64, |m, j| m | 1 << j)
        })
        .collect();
    let forbid_after = (0..n)
        .map(|_| (neighbours && rng.random_bool(0.4)).then(|| rng.random_range(0..n)))
        .collect();
    Precedence {
        after,
        forbid_after,
        set_only: !neighbours,
    }
}

#[test]
fn search_agrees_with_brute_force_on_random_problems() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(21);
    let (mut found, mut none) = (0, 0);
    let mut mixed_dead_prunes = 0;
    for case in 0..300 {
        let n = rng.random_range(2..7);
        let p = random_precedence(&mut rng, n, case % 2 == 1);
        let out = search(&p, &Limits::default(), &mut PrefixTrie::new());
        if !p.set_only {
            mixed_dead_prunes += out.stats.dead_set_prunes;
        }
        let (brute, _) = brute_force(&p);
        match (&out.answer, brute) {
            (Answer::Found { order, .. }, Some(b)) => {
                // Same first order in the same enumeration, and it re-checks as feasible.
                assert_eq!(order, &b, "case {case}");
                let mut st = p.initial();
                for &x in order {
                    st = p.check(&st, x).unwrap().0;
                }
                found += 1;
            }
            (Answer::NoOrder { blocked, .. }, None) => {
                assert!(blocked.iter().any(|m| !m.is_empty()));
                none += 1;
            }
            (a, b) => panic!("case {case}: search {a:?} vs brute force {b:?}"),
        }
    }
    assert!(found > 50 && none > 50, "{found} found, {none} infeasible");
    // With order-dependent reasons too, sets that failed for set-only reasons alone are
    // still pruned, and the answers above still equal brute force.
    assert!(mixed_dead_prunes > 0);
}

/// Every order fails at its last bend: without a set memo the search must walk
/// all n!/1 prefixes.
struct FailsLast(usize);

impl Checker for FailsLast {
    type State = usize;
    type Reason = ();
    type Choice = ();
    fn bend_count(&self) -> usize {
        self.0
    }
    fn initial(&self) -> usize {
        0
    }
    fn check(&self, done: &usize, _: usize) -> Result<(usize, ()), ()> {
        if done + 1 == self.0 {
            Err(())
        } else {
            Ok((done + 1, ()))
        }
    }
    fn reason_kind(_: &()) -> &'static str {
        "last"
    }
    fn future_depends_on_set_only(&self) -> bool {
        false
    }
}

#[test]
fn the_set_memo_collapses_order_independent_searches() {
    let mut with_memo = FailsLast(9);
    let plain = search(&with_memo, &Limits::default(), &mut PrefixTrie::new());
    assert!(matches!(plain.answer, Answer::NoOrder { .. }));
    // 9!/1! prefixes of length ≤ 8 were extended.
    assert_eq!(
        plain.stats.nodes,
        (1..=8)
            .map(|k| (9 - k + 1..=9).product::<u64>())
            .sum::<u64>()
    );
    struct SetOnly(FailsLast);
    impl Checker for SetOnly {
        type State = usize;
        type Reason = ();
        type Choice = ();
        fn bend_count(&self) -> usize {
            self.0.0
        }
        fn initial(&self) -> usize {
            0
        }
        fn check(&self, s: &usize, b: usize) -> Result<(usize, ()), ()> {
            self.0.check(s, b)
        }
        fn reason_kind(_: &()) -> &'static str {
            "last"
        }
        fn future_depends_on_set_only(&self) -> bool {
            true
        }
    }
    with_memo.0 = 9;
    let memo = search(
        &SetOnly(with_memo),
        &Limits::default(),
        &mut PrefixTrie::new(),
    );
    assert!(matches!(memo.answer, Answer::NoOrder { .. }));
    // At most one expansion per subset of the 9 bends.
    assert!(memo.stats.nodes < 1 << 9, "{}", memo.stats.nodes);
    assert!(memo.stats.dead_set_prunes > 0);
}

#[test]
fn limits_and_cancellation_stop_promptly_with_statistics() {
    let p = FailsLast(12);
    let limits = Limits {
        nodes: Some(1000),
        ..Limits::default()
    };
    let out = search(&p, &limits, &mut PrefixTrie::new());
    assert!(matches!(out.answer, Answer::LimitReached));
    assert!(out.stats.nodes >= 1000 && out.stats.nodes < 1100);
    let cancel = Arc::new(AtomicBool::new(true));
    let limits = Limits {
        cancel: Some(cancel),
        ..Limits::default()
    };
    let out = search(&p, &limits, &mut PrefixTrie::new());
    assert!(matches!(out.answer, Answer::LimitReached));
    assert_eq!(out.stats.checks, 0);
    let limits = Limits {
        time: Some(Duration::from_millis(20)),
        ..Limits::default()
    };
    let t = Instant::now();
    let out = search(&p, &limits, &mut PrefixTrie::new());
    assert!(t.elapsed() < Duration::from_millis(500));
    assert!(matches!(out.answer, Answer::LimitReached));
    assert!(out.stats.nodes > 0);
}

#[test]
fn permutations_enumerate_free_end_first() {
    let mut v = vec![2, 1, 0];
    let mut all = vec![v.clone()];
    while next_permutation_desc(&mut v) {
        all.push(v.clone());
    }
    assert_eq!(all.len(), 6);
    assert_eq!(all[1], vec![2, 0, 1]);
    assert_eq!(all[5], vec![0, 1, 2]);
}

/// Dead sets proved by a relaxation (the task level, for the plan level) prune a
/// stricter search: it never enters them, and it finds what it would have found among
/// the rest; the run hands back what it was given plus what it proved.
#[test]
fn known_dead_sets_are_never_entered() {
    let free = Precedence {
        after: vec![0; 4],
        forbid_after: vec![None; 4],
        set_only: false,
    };
    let known: std::collections::HashSet<DoneSet> =
        [DoneSet::default().with(3)].into_iter().collect();
    let r = run_knowing_dead(
        &free,
        &Limits::default(),
        Mode::First,
        &mut PrefixTrie::new(),
        known,
    );
    let Answer::Found { order, .. } = r.answer else {
        panic!("an order exists");
    };
    assert_eq!(
        order,
        vec![2, 3, 1, 0],
        "free end first, without starting at bend 4"
    );
    assert_eq!(r.stats.dead_set_prunes, 1);
    assert!(r.dead.contains(&DoneSet::default().with(3)));
    // With every one-bend start dead, nothing is simulated at all.
    let all: std::collections::HashSet<DoneSet> =
        (0..4).map(|b| DoneSet::default().with(b)).collect();
    let r = run_knowing_dead(
        &free,
        &Limits::default(),
        Mode::First,
        &mut PrefixTrie::new(),
        all,
    );
    assert!(matches!(r.answer, Answer::NoOrder { .. }));
    assert_eq!(r.stats.checks, 0);
}
