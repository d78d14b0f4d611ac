//! The rollers meet the wire where the wire is, on every arc in any orientation: for the
//! helix and the spring of examples/parts, each bend of the plan is re-made by the
//! simulator, and this test measures, on the exact centre line sampled every 2 µm, that
//! the die touches the held wire and the punch the free wire at the angles the machine
//! program gives (no gap, no overlap), and that nothing else comes closer.
mod common;
use common::{stdout, wirebend};
use wirebend::bend::Winding;
use wirebend::geom::Frame;
use wirebend::machine::Tooling;
use wirebend::plan::document::Plan;
use wirebend::sim::Simulator;
use wirebend::wire::WireState;

/// Closest horizontal approach of the wire `state`, placed by `placement`, to the
/// vertical axis through `axis` within the rollers' slab (m).
fn approach(state: &WireState, placement: &Frame, axis: [f64; 2], half_height: f64) -> f64 {
    let chain = &state.chain;
    let n = (chain.length() / 2e-6).ceil() as usize;
    (0..=n)
        .map(|k| placement.point(chain.point_at(chain.length() * k as f64 / n as f64)))
        .filter(|p| p.z.abs() <= half_height)
        .map(|p| (p.x - axis[0]).hypot(p.y - axis[1]))
        .fold(f64::INFINITY, f64::min)
}

fn planned(part: &str) -> Plan {
    let dir = std::env::temp_dir().join(format!("wirebend-contacts-{}-{part}", std::process::id()));
    let o = wirebend(&[
        "plan",
        &format!("examples/parts/{part}.csv"),
        "-o",
        dir.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(0), "{part}: {}", stdout(&o));
    serde_json::from_str(&std::fs::read_to_string(dir.join("plan.json")).unwrap()).unwrap()
}

fn rollers_touch_the_wire_exactly(part: &str) {
    let plan = planned(part);
    let set = &plan.bend_set;
    let tooling = Tooling::with_material(
        plan.machine.clone(),
        plan.material.clone(),
        set.wire_diameter,
    )
    .unwrap();
    let rho = tooling.side_radius + set.wire_diameter / 2.0;
    let (c, h) = (tooling.centre_distance, tooling.roller_half_height);
    let sim = Simulator::new(tooling);
    let cumulative = set.cumulative_rotations();
    let mut state = WireState::straight(set);
    let mut rotated = 0;
    for (k, step) in plan.sequence.iter().enumerate() {
        let o = sim
            .apply(
                &state,
                set,
                step.bend,
                cumulative[step.bend],
                step.direction,
            )
            .unwrap_or_else(|e| panic!("{part} step {}: {e}", k + 1));
        let m = o.machine;
        let at = |a: f64| [c * a.cos(), c * a.sin()];
        let die = approach(&state, &o.placement, [c, 0.0], h);
        let start = approach(&state, &o.placement, at(m.punch_start), h);
        // At its end the punch holds the wire wound to the commanded angle, before it
        // springs back.
        let wound = state.with_bend(&Winding {
            s: set.bends[step.bend].s,
            cumulative_rotation: cumulative[step.bend],
            angle: m.commanded,
            lift: set.bends[step.bend].lift,
            bend_radius: sim.tooling.bend_radius,
        });
        let end = approach(&wound, &o.placement, at(m.punch_end), h);
        for (what, d) in [
            ("die", die),
            ("punch at start", start),
            ("punch at end", end),
        ] {
            assert!(
                (d - rho).abs() < 1e-6,
                "{part} step {} (bend {}): the {what} is {:.4} mm from the wire's centre line, the contact distance is {:.4} mm",
                k + 1,
                step.bend + 1,
                d * 1e3,
                rho * 1e3
            );
        }
        let placed = state.chain.transformed(&o.placement);
        if placed.pieces.iter().any(|p| {
            p.screw
                .is_some_and(|s| s.axis.z.abs() < 1.0 - 1e-9 || s.advance != 0.0)
        }) {
            rotated += 1;
        }
        state = o.state;
    }
    // The case this guards: earlier arcs turned out of the bending plane.
    assert!(
        rotated >= 3,
        "{part}: only {rotated} bends met rotated arcs"
    );
}

#[test]
fn the_one_turn_helix_is_touched_where_its_arcs_are() {
    rollers_touch_the_wire_exactly("helix_r25_1turn");
}

#[test]
fn the_three_coil_spring_is_touched_where_its_arcs_are() {
    rollers_touch_the_wire_exactly("spring_r25_3coil");
}
