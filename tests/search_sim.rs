//! The search on the real simulator: complete (it finds an order exactly when brute
//! force over every order does) and sound (its order re-simulates as feasible).
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use wirebend::machine::Machine;
use wirebend::plan::TaskChecker;
use wirebend::plan::experiment::experiment_set;
use wirebend::search::{Answer, Checker, Limits, PrefixTrie, brute_force, search};
use wirebend::sim::Simulator;

#[test]
fn search_is_complete_and_sound_against_brute_force() {
    let sim = Simulator::new(Machine::default(), 1.6e-3);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(4);
    let (mut found, mut none) = (0, 0);
    for case in 0..40 {
        let n = 3 + case % 4; // 3..=6
        let max = [45f64, 90.0, 135.0, 180.0][case % 4].to_radians();
        let Some(set) = experiment_set(&mut rng, n, max, &sim, 50) else {
            continue;
        };
        let checker = TaskChecker::new(&sim, &set);
        let out = search(&checker, &Limits::default(), &mut PrefixTrie::new());
        let (brute, _) = brute_force(&checker);
        match (&out.answer, &brute) {
            (Answer::Found { order, .. }, Some(b)) => {
                assert_eq!(
                    order, b,
                    "case {case}: same first order in the same enumeration"
                );
                let mut state = checker.initial();
                for &i in order {
                    state = checker
                        .check(&state, i)
                        .expect("the found order re-simulates")
                        .0;
                }
                found += 1;
            }
            (Answer::NoOrder { .. }, None) => none += 1,
            (a, b) => panic!(
                "case {case}: search {:?} but brute force {b:?}",
                matches!(a, Answer::Found { .. })
            ),
        }
    }
    assert!(found >= 10, "{found} feasible, {none} infeasible");
}
