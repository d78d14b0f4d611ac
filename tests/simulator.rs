//! The simulator against independent computations: the forward model (order
//! independence), invariants of each bend, and crafted feasible/infeasible cases.
use rand::{Rng, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::f64::consts::FRAC_PI_2;
use wirebend::bend::{Bend, BendParams, BendSet, build_bend_set, forward_chain};
use wirebend::geom::Vec3;
use wirebend::machine::{Machine, Tooling};
use wirebend::sim::{Direction, Infeasible, Phase, Simulator};
use wirebend::wire::WireState;

fn set_of(bends: Vec<Bend>, stock: f64) -> BendSet {
    BendSet::new(&Tooling::default().bend_params(0.1, false), stock, bends)
}

/// Runs `order`, trying both directions per bend; checks invariants on the way.
fn run(
    sim: &Simulator,
    set: &BendSet,
    order: &[usize],
) -> Result<WireState, (usize, Vec<Infeasible>)> {
    let cum = set.cumulative_rotations();
    let mut state = WireState::straight(set);
    for &i in order {
        let mut reasons = Vec::new();
        let mut next = None;
        for d in Direction::BOTH {
            match sim.apply(&state, set, i, cum[i], d) {
                Ok(o) => {
                    next = Some(o);
                    break;
                }
                Err(r) => reasons.push(r),
            }
        }
        let Some(o) = next else {
            return Err((i, reasons));
        };
        // Wire length is preserved and the held part does not move.
        assert!((o.state.length() - state.length()).abs() < 1e-12);
        let s = set.bends[i].s;
        for k in 0..=20 {
            let q = s * k as f64 / 20.0;
            assert!(o.state.frame_at(q).pos.distance(state.frame_at(q).pos) < 1e-12);
        }
        // The placement rests the bend point on the centre roller's bend circle.
        let p = o.placement.point(o.state.frame_at(s).pos);
        assert!((p.truncate().length() - 10.8e-3).abs() < 1e-9);
        assert!(p.z.abs() < 1e-9);
        state = o.state;
    }
    Ok(state)
}

#[test]
fn straight_flange_contacts_match_the_closed_form() {
    let set = set_of(
        vec![Bend {
            s: 0.15,
            angle: FRAC_PI_2,
            rotation: 0.0,
            lift: 0.0,
            commanded: FRAC_PI_2,
        }],
        0.25,
    );
    let tooling = Tooling::new(Machine::default(), 1.6e-3).unwrap();
    let home = tooling.straight_plate_angle;
    let sim = Simulator::new(tooling);
    let o = sim
        .apply(
            &WireState::straight(&set),
            &set,
            0,
            0.0,
            Direction::Positive,
        )
        .unwrap();
    assert!((o.machine.plate_angle - home).abs() < 1e-12);
    // First contact one home angle beyond the plate angle; the punch then turns by θ.
    assert!((o.machine.punch_start - 2.0 * home).abs() < 1e-9);
    assert!((o.machine.punch_end - o.machine.punch_start - FRAC_PI_2).abs() < 1e-9);
    let neg = sim
        .apply(
            &WireState::straight(&set),
            &set,
            0,
            0.0,
            Direction::Negative,
        )
        .unwrap();
    assert!((neg.machine.punch_start - (std::f64::consts::TAU - 2.0 * home)).abs() < 1e-9);
    assert_eq!(neg.machine.motor_start_steps, -o.machine.motor_start_steps);
}

#[test]
fn a_free_end_shorter_than_the_minimum_flange_fails_for_that_reason() {
    // 10 mm of free wire after the arc; the minimum flange is 15.0 mm.
    let arc = FRAC_PI_2 * 10.8e-3;
    let set = set_of(
        vec![Bend {
            s: 0.15,
            angle: FRAC_PI_2,
            rotation: 0.0,
            lift: 0.0,
            commanded: FRAC_PI_2,
        }],
        0.15 + arc + 0.010,
    );
    let sim = Simulator::new(Tooling::default());
    for d in Direction::BOTH {
        let e = sim
            .apply(&WireState::straight(&set), &set, 0, 0.0, d)
            .unwrap_err();
        assert!(matches!(e, Infeasible::FlangeTooShort { .. }), "{e}");
    }
    // With 16 mm it works.
    let set = set_of(set.bends.clone(), 0.15 + arc + 0.016);
    assert!(
        sim.apply(
            &WireState::straight(&set),
            &set,
            0,
            0.0,
            Direction::Positive
        )
        .is_ok()
    );
}

#[test]
fn a_leg_bent_down_hits_the_body_in_one_order_but_not_the_other() {
    let mm = |x: f64, y: f64, z: f64| Vec3::new(x, y, z) * 1e-3;
    let pts = [
        mm(0.0, 0.0, 0.0),
        mm(50.0, 0.0, 0.0),
        mm(50.0, 50.0, 0.0),
        mm(50.0, 50.0, 50.0),
        mm(0.0, 50.0, 50.0),
        mm(0.0, 0.0, 50.0),
        mm(0.0, 0.0, 5.0),
    ];
    let params = BendParams {
        wire_diameter: 1.6e-3,
        bend_radius: 10.8e-3,
        grip_allowance: 0.1,
        min_flange: 15e-3,
        free_end_margin: 0.0,
        merge_short: false,
        springback: Default::default(),
    };
    let set = build_bend_set(&pts, &params, None).unwrap().bend_set;
    let sim = Simulator::new(Tooling::default());
    let final_state = run(&sim, &set, &[4, 3, 2, 1, 0]).expect("free end first works");
    let exact = forward_chain(&set);
    for k in 0..=100 {
        let s = set.stock_length * k as f64 / 100.0;
        assert!(final_state.frame_at(s).pos.distance(exact.point_at(s)) < 1e-9);
    }
    let (blocked, reasons) = run(&sim, &set, &[0, 1, 2, 3, 4]).unwrap_err();
    assert_eq!(blocked, 4);
    for r in &reasons {
        match r {
            Infeasible::Collision {
                phase: Phase::Before,
                part,
                ..
            } => assert_eq!(part, "top plate"),
            other => panic!("unexpected reason {other}"),
        }
    }
}

#[test]
fn closing_a_loop_through_the_held_part_is_caught() {
    // Three 120° bends with 40 mm sides close a triangle whose last leg runs back across
    // the held straight.
    let a = 120f64.to_radians();
    let r = 10.8e-3;
    let side = 0.04;
    let arc = a * r;
    let gap = side - 2.0 * r * (a / 2.0).tan();
    let s0 = 0.1;
    let bends: Vec<Bend> = (0..3)
        .map(|k| Bend {
            s: s0 + k as f64 * (arc + gap),
            angle: a,
            rotation: 0.0,
            lift: 0.0,
            commanded: a,
        })
        .collect();
    let set = set_of(bends, s0 + 3.0 * arc + 2.0 * gap + 0.06);
    let sim = Simulator::new(Tooling::default());
    let (blocked, reasons) = run(&sim, &set, &[2, 1, 0]).unwrap_err();
    // After the last bend, winding the middle one swings the closing leg, in the
    // bending plane, through the held straight: either direction.
    assert_eq!(blocked, 1);
    assert_eq!(reasons.len(), 2);
    assert!(
        reasons.iter().all(|r| matches!(
            r,
            Infeasible::SelfIntersection {
                phase: Phase::During,
                ..
            }
        )),
        "{reasons:?}"
    );
}

/// Any order in which every bend succeeds ends in the forward model's shape. Seeded
/// random sets; at least a third of them must be feasible so the check is not vacuous.
#[test]
fn feasible_orders_reach_the_forward_model() {
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(11);
    let sim = Simulator::new(Tooling::default());
    let r = 10.8e-3;
    let cases = 60;
    let mut feasible = 0;
    for _ in 0..cases {
        let n = rng.random_range(2..5);
        let mut s = 0.1;
        let mut bends = Vec::new();
        for k in 0..n {
            let a: f64 = rng.random_range(0.3..1.6);
            let lift: f64 = if rng.random_bool(0.3) {
                rng.random_range(-0.15..0.15)
            } else {
                0.0
            };
            let rotation = if k == 0 {
                0.0
            } else {
                rng.random_range(-3.1..3.1)
            };
            bends.push(Bend {
                s,
                angle: a,
                rotation,
                lift,
                commanded: a,
            });
            s += a * r / lift.cos() + rng.random_range(0.025..0.06);
        }
        let set = set_of(bends, s + 0.03);
        set.validate().unwrap();
        let mut order: Vec<usize> = (0..n).collect();
        for i in (1..n).rev() {
            order.swap(i, rng.random_range(0..=i));
        }
        if let Ok(state) = run(&sim, &set, &order) {
            feasible += 1;
            let exact = forward_chain(&set);
            for k in 0..=50 {
                let q = set.stock_length * k as f64 / 50.0;
                let d = state.frame_at(q).pos.distance(exact.point_at(q));
                assert!(d < 1e-9, "order {order:?}, s = {q}: {d}");
            }
        }
    }
    assert!(
        feasible * 3 >= cases,
        "only {feasible} of {cases} random sets were feasible"
    );
}

/// The punch's way to its start: from the die side it reaches the free flange at first
/// contact; from its zero opposite the die it would have to cross the wire.
#[test]
fn the_punch_path_to_the_start_is_checked_against_the_placed_wire() {
    let sim = Simulator::new(Tooling::default());
    let set = set_of(
        vec![Bend {
            s: 0.15,
            angle: FRAC_PI_2,
            rotation: 0.0,
            lift: 0.0,
            commanded: FRAC_PI_2,
        }],
        0.25,
    );
    let straight = WireState::straight(&set);
    let o = sim
        .apply(&straight, &set, 0, 0.0, Direction::Positive)
        .unwrap();
    let start = o.machine.punch_start;
    let (lo, _) = Machine::default().punch_limits();
    assert!(
        sim.punch_path_clear(&straight, &o.placement, lo, start)
            .is_ok()
    );
    assert!(
        sim.punch_path_clear(&straight, &o.placement, start - 0.05, start)
            .is_ok()
    );
    let zero = Machine::default().punch.zero_deg.to_radians();
    assert_eq!(
        sim.punch_path_clear(&straight, &o.placement, zero, start),
        Err(Infeasible::PunchPathBlocked {
            from: zero,
            to: start
        })
    );
    // Past the contact, the punch would be inside the flange.
    assert!(
        sim.punch_path_clear(&straight, &o.placement, start + 0.2, start)
            .is_err()
    );
}
