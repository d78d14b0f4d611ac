//! The planner's checkers: the kinematic simulator as the search's task-level checker
//! (the motion level joins it with the grasp and motion modules), and the paper's
//! sequence experiment.

pub mod experiment;

use crate::bend::BendSet;
use crate::search::Checker;
use crate::sim::{Direction, Infeasible, Simulator};
use crate::wire::WireState;

/// Task level: a bend is feasible next if the simulator can make it in either
/// direction. The direction does not change the wire's shape, so taking the first that
/// works loses no order; the shape after a set of bends does not depend on their order,
/// so dead ends are memoised by set.
pub struct TaskChecker<'a> {
    pub sim: &'a Simulator,
    pub set: &'a BendSet,
    cumulative: Vec<f64>,
    pub directions: Vec<Direction>,
}

impl<'a> TaskChecker<'a> {
    pub fn new(sim: &'a Simulator, set: &'a BendSet) -> Self {
        TaskChecker {
            sim,
            set,
            cumulative: set.cumulative_rotations(),
            directions: Direction::BOTH.to_vec(),
        }
    }
}

impl Checker for TaskChecker<'_> {
    type State = WireState;
    type Reason = Infeasible;
    type Choice = Direction;

    fn bend_count(&self) -> usize {
        self.set.bends.len()
    }

    fn initial(&self) -> WireState {
        WireState::straight(self.set)
    }

    fn check(&self, state: &WireState, bend: usize) -> Result<(WireState, Direction), Infeasible> {
        let mut first = None;
        for &d in &self.directions {
            match self
                .sim
                .apply(state, self.set, bend, self.cumulative[bend], d)
            {
                Ok(o) => return Ok((o.state, d)),
                Err(r) => {
                    first.get_or_insert(r);
                }
            }
        }
        Err(first.expect("at least one direction is tried"))
    }

    fn reason_kind(reason: &Infeasible) -> &'static str {
        reason.kind()
    }

    fn future_depends_on_set_only(&self) -> bool {
        true
    }
}
