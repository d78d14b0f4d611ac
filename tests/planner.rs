//! The combined checker (simulator + motion level) in the search: its answer for a prefix
//! depends on the order of the bends, so the dead-set memo is off; the search must still
//! find exactly the first order that brute force over every order finds, and a complete
//! plan from it must pass the independent check.
use rand::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;
use wirebend::machine::{Machine, Tooling};
use wirebend::plan::document::{Input, Status};
use wirebend::plan::experiment::experiment_set;
use wirebend::plan::motion_level::{LegCache, MotionConfig, PlanChecker};
use wirebend::plan::planner::{Settings, default_rrt, plan_bend_set};
use wirebend::plan::verify::verify;
use wirebend::robot::{CellFile, HandE};
use wirebend::search::{Answer, Checker, Limits, PrefixTrie, brute_force, search};
use wirebend::sim::Simulator;

#[test]
fn search_with_the_motion_level_equals_brute_force_and_plans_check() {
    let machine = Machine::default();
    let sim = Simulator::new(Tooling::new(machine.clone(), 1.6e-3).unwrap());
    let cell_file = CellFile::default();
    let cell = cell_file.build(&machine);
    let gripper = HandE::closed_on(1.6e-3);
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let mut compared = 0;
    for case in 0..6 {
        let n = 3 + case % 2;
        let Some(set) = experiment_set(&mut rng, n, 90f64.to_radians(), &sim, 50) else {
            continue;
        };
        let config = MotionConfig {
            rrt: default_rrt(&cell, 1),
            motion_attempts: 8,
            grasp_spacing: 0.02,
            roll_step: 15f64.to_radians(),
            regrasp: true,
            deadline: None,
            directions: wirebend::sim::Direction::BOTH.to_vec(),
        };
        let cache = LegCache::default();
        let checker = PlanChecker::new(&sim, &set, &cell, &gripper, config, &cache);
        assert!(!checker.future_depends_on_set_only());
        let out = search(&checker, &Limits::default(), &mut PrefixTrie::new());
        let (brute, _) = brute_force(&checker);
        match (&out.answer, &brute) {
            (Answer::Found { order, .. }, Some(b)) => assert_eq!(order, b, "case {case}"),
            (Answer::NoOrder { .. }, None) => {}
            (a, b) => panic!("case {case}: search {a:?} vs brute force {b:?}"),
        }
        compared += 1;

        // The full plan (with its transits) passes the independent check.
        let input = Input::of_bend_set(&set, &format!("case {case}"));
        let plan = plan_bend_set(
            &set,
            input,
            &sim.tooling,
            &cell_file,
            &Settings::default(),
            &|_| {},
        )
        .unwrap();
        if plan.status == Status::Planned {
            let report = verify(&plan);
            assert!(
                report.violations.is_empty(),
                "case {case}: {:?}",
                report.violations
            );
            assert_eq!(report.bends_simulated, n);
        }
    }
    assert!(compared >= 4, "only {compared} sets compared");
}
