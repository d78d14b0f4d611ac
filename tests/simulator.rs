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
        tight_turns: false,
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

/// The punch's first contact found by sweeping it in 1e-5 rad steps against the exact
/// wire (its points every 2 µm of arc length, from the chain) beyond arc length `from`,
/// placed by `placement`: coarse steps with the contact distance grown by what a step
/// can move, then fine steps from the coarse hit.
fn swept_contact(
    state: &WireState,
    placement: &wirebend::geom::Frame,
    from: f64,
    start: f64,
    tooling: &Tooling,
) -> f64 {
    let c = tooling.centre_distance;
    let rho = tooling.side_radius + tooling.wire_diameter / 2.0;
    let n = ((state.length() - from) / 2e-6) as usize;
    let pts: Vec<(f64, f64)> = (1..=n)
        .map(|k| placement.point(state.frame_at(from + k as f64 * 2e-6).pos))
        .filter(|p| p.z.abs() <= tooling.roller_half_height)
        .filter(|p| (p.truncate().length() - c).abs() <= rho + 1e-3)
        .map(|p| (p.x, p.y))
        .collect();
    let hit = |psi: f64, reach: f64| {
        let (px, py) = (c * psi.cos(), c * psi.sin());
        pts.iter().any(|&(x, y)| (x - px).hypot(y - py) <= reach)
    };
    // No point within ρ + c·coarse of the punch at ψ: no contact within ±coarse of ψ.
    let coarse = 1e-3;
    let mut psi = start;
    loop {
        if hit(psi, rho + c * coarse) {
            let mut fine = (psi - coarse).max(start);
            while fine <= psi + coarse {
                if hit(fine, rho) {
                    return fine;
                }
                fine += 1e-5;
            }
        }
        psi += coarse;
        assert!(psi < start + 6.0, "no contact");
    }
}

#[test]
fn the_punch_meets_an_earlier_arc_where_it_is_not_on_its_chords() {
    // Bend 2 is made first; bend 1's free flange is a 4 mm straight, shorter than the
    // minimum flange, so the punch presses on bend 2's arc, before and after bending.
    // On the collision chords (0.1 mm sag) a 28.7° bend came out 0.55° over-bent.
    let r = 10.8e-3;
    let first = 28.7f64.to_radians();
    let second = 70f64.to_radians();
    let s1 = 0.12;
    let s2 = s1 + first * r + 4e-3;
    let set = set_of(
        vec![Bend::planar(s1, first, 0.0), Bend::planar(s2, second, 0.0)],
        s2 + second * r + 0.06,
    );
    let tooling = Tooling::default();
    let sim = Simulator::new(tooling.clone());
    let cum = set.cumulative_rotations();
    let straight = WireState::straight(&set);
    let after_second = sim
        .apply(&straight, &set, 1, cum[1], Direction::Positive)
        .expect("bend 2 on the straight wire")
        .state;
    let o = sim
        .apply(&after_second, &set, 0, cum[0], Direction::Positive)
        .expect("bend 1 pressed on bend 2's arc");
    let lo = tooling.punch_min;
    let start = swept_contact(&after_second, &o.placement, s1, lo, &tooling);
    let end_from = s1 + first * r;
    let end = swept_contact(
        &o.state,
        &o.placement,
        end_from,
        o.machine.punch_start,
        &tooling,
    );
    let tol = 0.01f64.to_radians();
    assert!(
        (o.machine.punch_start - start).abs() < tol,
        "start {:.4}° vs swept {:.4}°",
        o.machine.punch_start.to_degrees(),
        start.to_degrees()
    );
    assert!(
        (o.machine.punch_end - end).abs() < tol,
        "end {:.4}° vs swept {:.4}°",
        o.machine.punch_end.to_degrees(),
        end.to_degrees()
    );
}

/// A material file's worth of springback: the same law both ways.
fn material_with(law: wirebend::material::LawSpec) -> wirebend::material::Material {
    let mut m = wirebend::material::Material::named("galvanised-steel-1.6").unwrap();
    m.name = "test law".into();
    m.springback = wirebend::material::SpringbackSpec {
        both: Some(law),
        positive: None,
        negative: None,
    };
    m
}

#[test]
fn compensated_commands_spring_back_to_the_bend_set() {
    use wirebend::material::LawSpec;
    // Random bend sets and random laws (linear, and monotone tables): the simulator winds
    // each bend's commanded angle on the roller and releases it by the law; the wire must
    // then be the bend set's own forward model, to 1 µm.
    let mut rng = Xoshiro256PlusPlus::seed_from_u64(14);
    let mut made = 0;
    let cases = 48;
    for case in 0..cases {
        let law = if case % 2 == 0 {
            LawSpec::Linear {
                gain: rng.random_range(0.85..0.99),
                offset_deg: rng.random_range(0.0..3.0),
            }
        } else {
            let mut c = 10.0;
            let mut r = 9.0;
            let mut points = vec![[c, r]];
            for _ in 0..5 {
                let dc = rng.random_range(15.0..40.0);
                c += dc;
                r += dc * rng.random_range(0.85..0.99);
                points.push([c, r]);
            }
            LawSpec::Table { points_deg: points }
        };
        let tooling =
            Tooling::with_material(Machine::default(), Some(material_with(law)), 1.6e-3).unwrap();
        let sb = &tooling.springback;
        let n = rng.random_range(1..6);
        let mut s = 0.1;
        let mut bends = Vec::new();
        for i in 0..n {
            let angle: f64 = rng.random_range(20f64..110.0).to_radians()
                * if rng.random_bool(0.3) { -1.0 } else { 1.0 };
            let commanded = sb.design(angle).unwrap().commanded;
            bends.push(Bend {
                s,
                angle,
                rotation: if i == 0 {
                    0.0
                } else {
                    rng.random_range(-3.0..3.0)
                },
                lift: 0.0,
                commanded,
            });
            s += commanded.abs() * tooling.bend_radius + rng.random_range(0.03..0.06);
        }
        let params = tooling.bend_params(0.1, false);
        let set = BendSet::new(&params, s + 0.02, bends);
        tooling.accepts(&set).unwrap();
        let sim = Simulator::new(tooling.clone());
        let order: Vec<usize> = (0..n).rev().collect();
        let Ok(state) = run(&sim, &set, &order) else {
            continue;
        };
        made += 1;
        let exact = forward_chain(&set);
        let worst = (0..=400)
            .map(|k| {
                let q = set.stock_length * k as f64 / 400.0;
                state.frame_at(q).pos.distance(exact.point_at(q))
            })
            .fold(0.0, f64::max);
        assert!(worst < 1e-6, "case {case}: {worst:e} m from the bend set");
        // The punch wound more than each bend keeps: the law's own compensation.
        assert!(set.bends.iter().all(|b| b.commanded.abs() > b.angle.abs()));
    }
    assert!(
        made >= cases / 2,
        "only {made} of {cases} random sets could be made"
    );
}

#[test]
fn uncompensated_bends_spring_back_far_from_the_curve() {
    // The square built without springback, then each bend released by the law
    // (released = 0.955·commanded − 1.2°): every 90° comes out 84.75°, and the part
    // misses its curve by centimetres. The compensated bend set makes the curve.
    use wirebend::material::LawSpec;
    let law = LawSpec::Linear {
        gain: 0.955,
        offset_deg: 1.2,
    };
    let mm = |x: f64, y: f64| Vec3::new(x * 1e-3, y * 1e-3, 0.0);
    let square = [
        mm(0.0, 0.0),
        mm(50.0, 0.0),
        mm(50.0, 50.0),
        mm(0.0, 50.0),
        mm(0.0, 12.0),
    ];
    let desired: Vec<Vec3> = square
        .windows(2)
        .flat_map(|w| (0..100).map(move |k| w[0].lerp(w[1], k as f64 / 100.0)))
        .collect();
    let plain = Tooling::default();
    let uncompensated = build_bend_set(&square, &plain.bend_params(0.1, false), None)
        .unwrap()
        .bend_set;
    let mut sprung = uncompensated.clone();
    for b in &mut sprung.bends {
        b.commanded = b.angle;
        b.angle = (0.955 * b.angle.to_degrees() - 1.2).to_radians();
    }
    let miss = wirebend::geom::deviation(&desired, &forward_chain(&sprung).sample_points(1e-6)).max;
    assert!(miss > 8e-3, "{} mm", miss * 1e3);
    let compensating =
        Tooling::with_material(Machine::default(), Some(material_with(law)), 1.6e-3).unwrap();
    let set = build_bend_set(&square, &compensating.bend_params(0.1, false), None)
        .unwrap()
        .bend_set;
    let sim = Simulator::new(compensating);
    let state = run(&sim, &set, &[2, 1, 0]).expect("free end first");
    let made = wirebend::geom::deviation(&desired, &state.chain.sample_points(1e-6)).max;
    // Only the rounding of the sharp corners by the released radius remains.
    let rounding = set.released_radius(0) * (2f64.sqrt() - 1.0);
    assert!(made <= rounding + 1e-6, "{} mm", made * 1e3);
}
